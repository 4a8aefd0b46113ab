# The talus Python module: build/python/talus/ holds the package (its .py files copied) and the
# compiled _talus beside them, so `PYTHONPATH=build/python /usr/bin/python3 -c "import talus"`
# works from the build folder (docs/python.md).
talus_library(talus_lib_pic ON)
pybind11_add_module(_talus module.cpp)
target_link_libraries(_talus PRIVATE talus_lib_pic)
target_compile_options(_talus PRIVATE ${TALUS_WARNINGS} -Wno-shadow)
set(TALUS_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/talus)
set_target_properties(_talus PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TALUS_PYTHON_DIR})
foreach(part __init__ folders scene)
  configure_file(talus/${part}.py ${TALUS_PYTHON_DIR}/${part}.py COPYONLY)
endforeach()

# `cmake --install build --component python`: the package into Debian's Python's own folder for
# local packages (/usr/local/lib/python3.X/dist-packages under the default prefix), where
# /usr/bin/python3 finds it with no PYTHONPATH.
set(TALUS_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/talus
    CACHE STRING "Where `cmake --install` puts the talus package, under the prefix")
install(TARGETS _talus LIBRARY DESTINATION ${TALUS_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES talus/__init__.py talus/folders.py talus/scene.py DESTINATION ${TALUS_PYTHON_INSTALL_DIR} COMPONENT python)
