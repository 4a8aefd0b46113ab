#include "scenario/schema.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <stdexcept>

#include "contact/registry.hpp"
#include "engine/simulation.hpp"
#include "geometry/flume.hpp"

namespace talus {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

KeyDecl F(std::string p, std::string unit, std::string def, double lo, double hi, bool lo_open,
          bool hi_open, std::string doc, bool required = false) {
  KeyDecl k{std::move(p), KeyType::Float, std::move(unit), std::move(def), lo, hi, lo_open,
            hi_open, required, {}, std::move(doc)};
  return k;
}
KeyDecl T(std::string p, KeyType t, std::string unit, std::string def, std::string doc,
          bool required = false, std::vector<std::string> choices = {}) {
  KeyDecl k{std::move(p), t, std::move(unit), std::move(def), -kInf, kInf, false, false, required,
            std::move(choices), std::move(doc)};
  return k;
}
KeyDecl I(std::string p, std::string def, double lo, double hi, std::string doc) {
  KeyDecl k{std::move(p), KeyType::Int, "", std::move(def), lo, hi, false, false, false, {},
            std::move(doc)};
  return k;
}

// Defaults the engine and the flume generator own, printed into the declarations.
std::string num(double v) { return fmt::format("{}", v); }
std::string vec(const Vec3& v) { return fmt::format("[{}, {}, {}]", v.x, v.y, v.z); }
std::string yes(bool b) { return b ? "true" : "false"; }
std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::vector<KeyDecl> make_schema() {
  using K = KeyType;
  const SimulationConfig sim;
  const FlumeSpec flume;
  return {
      T("title", K::String, "", "\"\"", "Free text describing the run."),
      T("extends", K::String, "", "", "A base scenario file, relative to this one: the run is the base "
        "with this file's keys over it (tables merge key by key, arrays of tables such as [[insert]] "
        "element by element, other values are replaced). The resolved scenario.toml has it all."),
      T("time", K::Table, "", "", "Time stepping.", true),
      F("time.dt_s", "s", num(sim.dt_s), 0, kInf, true, false,
        "Fixed time step. Must not exceed the Rayleigh step of the smallest particle; a warning "
        "is printed above 20 % of it."),
      F("time.end_time_s", "s", "", 0, kInf, true, false, "Simulated time to run (run.mode = \"fixed\", "
        "where it is required)."),
      F("time.output_interval_s", "s", "end_time_s / 20 (fixed), 0.05 (flume)", 0, kInf, true, false,
        "Interval between snapshots."),
      T("run", K::Table, "", "", "How a run proceeds and ends."),
      T("run.mode", K::String, "", "\"fixed\"", "fixed: run time.end_time_s. flume: settle with the gate "
        "closed until the translational kinetic energy per particle is below settle_ke_per_particle_j, release "
        "(t = 0 of every wall and mesh schedule: the gate opens then), run until at rest or max_time_s.",
        false, {"fixed", "flume"}),
      F("run.settle_ke_per_particle_j", "J", "1e-6", 0, kInf, true, false, "flume: settling ends below this."),
      F("run.settle_max_s", "s", "2.0", 0, kInf, true, false, "flume: the release comes at the latest then."),
      F("run.rest_ke_per_particle_j", "J", "1e-6", 0, kInf, true, false,
        "flume: at rest when the translational kinetic energy per particle stays below this ..."),
      F("run.rest_duration_s", "s", "0.2", 0, kInf, false, false, "flume: ... for this long."),
      T("run.rest_rule", K::String, "", "\"energy\"", "flume: energy: at rest by the energy alone (above). deposit: "
        "also at rest once the deposit (runout_m, floor_centroid_m, deposit_mass_kg and the mean height of every "
        "profile bin, docs/analysis.md), measured every 0.05 s, has changed by no more than "
        "rest_deposit_tolerance_m (the mass by a thousandth of the whole) for rest_duration_s; an option, not the "
        "default (docs/performance.md, \"Work that changes nothing\").",
        false, {"energy", "deposit"}),
      F("run.rest_deposit_tolerance_m", "m", "0.005", 0, kInf, true, false,
        "flume, rest_rule = \"deposit\": the change in runout, floor centroid and profile heights below which the "
        "deposit counts as unchanged."),
      F("run.max_time_s", "s", "10.0", 0, kInf, true, false, "flume: the run ends at the latest this long after the release."),
      F("run.check_interval_s", "s", "0.01", 0, kInf, true, false, "flume: how often the energy is checked."),
      F("time.expected_max_speed_mps", "m/s", "sqrt(v0² + 2 g h), h = fall from the highest particle to the domain's bottom",
        0, kInf, true, false,
        "Highest impact speed expected, for the Hertz contact-time check."),
      T("physics", K::Table, "", "", "Body forces and the contact law."),
      T("physics.gravity_mps2", K::Vec3, "m/s²", vec(sim.gravity_mps2), "Gravitational acceleration."),
      T("physics.contact_model", K::String, "", "\"hertz_mindlin\"",
        "Contact law: Hertz-Mindlin with history (LIGGGHTS `hertz tangential history`), or the "
        "linear spring-dashpot example law.",
        false, Laws::names()),
      T("physics.tangential", K::String, "", std::string("\"") + DefaultTangential::name() + "\"",
        "Tangential form: \"coulomb\" floors the normal force at zero and caps the total tangential "
        "force (spring and damping) at μ F_n, so every contact obeys Coulomb's law; \"liggghts\" is "
        "LIGGGHTS' `tangential history`, bit for bit, whose damping may exceed the cap (docs/method.md).",
        false, TangentialForms::names()),
      T("physics.rolling_model", K::String, "", std::string("\"") + DefaultRolling::name() + "\"",
        "Rolling resistance (pairs[].rolling_*), as LIGGGHTS' `rolling_friction` models: \"cdt\" a "
        "constant torque μ_r F_n R* against the rolling; \"epsd\" an elastic-plastic spring "
        "k_r = 2.25 k_n μ_r² R*², capped at μ_r |F_n| R*, with a dashpot; \"epsd2\" the spring "
        "k_r = k_t R*², no dashpot; \"epsd3\" epsd with the stiffness factor a key (docs/method.md).",
        false, RollingModels::names()),
      F("physics.linear_stiffness_length_m", "m", "0.01", 0, kInf, true, false,
        "Linear law only: k_n = E* × this length."),
      T("domain", K::Table, "", "the flume's box with [flume]", "Axis-aligned simulation box; "
        "particles leaving it are removed and counted in lost_mass_kg. Required unless [flume] "
        "is given (then a box around the flume, open past the floor's end)."),
      T("domain.min_m", K::Vec3, "m", "", "Lower corner.", true),
      T("domain.max_m", K::Vec3, "m", "", "Upper corner.", true),
      T("neighbor", K::Table, "", "", "Neighbour search."),
      F("neighbor.skin_m", "m", "0.5 × smallest radius (0.25 × with clumps)", 0, kInf, true, false,
        "Verlet skin: pairs closer than r_i + r_j + skin are candidates; the list is rebuilt "
        "when a particle moved more than skin / 2."),
      T("limits", K::Table, "", "", "Run-time safety limits."),
      F("limits.max_overlap_ratio", "", num(sim.max_overlap_ratio), 0, 1, true, false,
        "Stop the run when an overlap exceeds this fraction of the smaller radius (1: where it "
        "has no meaning). Overlaps beyond 0.1 and 0.25 are counted and the deepest reported, in "
        "run.log and summary.json (deep_overlap_*)."),
      T("checkpoint", K::Table, "", "", "Checkpoints of the complete state, to continue an interrupted run "
        "with `talus run --resume DIR`: bit for bit the run that was never interrupted "
        "(docs/checkpoints.md). SIGINT and SIGTERM always write one; a run that ends normally "
        "removes its own."),
      F("checkpoint.every_s", "s", "none", 0, kInf, true, false, "Every this much simulated time "
        "(`talus run --checkpoint-every 0.1`)."),
      F("checkpoint.every_wall_s", "s", "600", 0, kInf, false, false, "Every this much wall-clock time "
        "(`--checkpoint-every 60s`); 0: none by wall clock."),
      I("checkpoint.keep", "2", 1, 1000, "The newest checkpoints kept (older ones are removed once a "
        "newer one is complete)."),
      T("output", K::Table, "", "", "What is written to the output folder."),
      T("output.vtk", K::Bool, "", "true", "Write particle snapshots as VTK PolyData (.vtp + .pvd)."),
      T("materials", K::Table, "", "", "Materials by name.", true),
      T("materials.*", K::Table, "", "", "One material."),
      F("materials.*.youngs_modulus_pa", "Pa", "", 0, kInf, true, false, "Young's modulus E.", true),
      F("materials.*.poisson_ratio", "", "", 0, 0.5, false, true, "Poisson's ratio ν.", true),
      F("materials.*.density_kgpm3", "kg/m³", "", 0, kInf, true, false,
        "Density; required for materials that particles use."),
      T("pairs", K::TableArray, "", "", "Coefficients per pair of materials (every pair that can "
        "touch must be given)."),
      T("pairs[].materials", K::StringArray, "", "", "The two material names.", true),
      F("pairs[].restitution", "", "", 0, 1, true, false, "Coefficient of restitution e.", true),
      F("pairs[].friction", "", "", 0, kInf, false, false, "Sliding friction coefficient μ.", true),
      F("pairs[].rolling_friction", "", "0", 0, kInf, false, false,
        "Rolling resistance μ_r (the torque's cap, physics.rolling_model); 0 = off."),
      F("pairs[].rolling_damping", "", "0", 0, kInf, false, false,
        "epsd and epsd3: the rolling dashpot's damping ratio η_r (C_r = 2 η_r sqrt(I_r k_r)); 0 = none."),
      F("pairs[].rolling_stiffness", "", "2.25", 0, kInf, true, false,
        "epsd3: the rolling spring's factor c_k in k_r = c_k k_n μ_r² R*²."),
      T("walls", K::TableArray, "", "", "Plane and rectangle walls."),
      T("walls[].type", K::String, "", "", "Wall kind.", true, {"plane", "rectangle"}),
      T("walls[].name", K::String, "", "\"wall<N>\"", "Name used in messages."),
      T("walls[].material", K::String, "", "", "Material name.", true),
      T("walls[].point_m", K::Vec3, "m", "", "plane: a point on it."),
      T("walls[].normal", K::Vec3, "", "", "plane: normal pointing to the particles' side."),
      T("walls[].origin_m", K::Vec3, "m", "", "rectangle: one corner."),
      T("walls[].edge1_m", K::Vec3, "m", "", "rectangle: first edge from the corner."),
      T("walls[].edge2_m", K::Vec3, "m", "", "rectangle: second edge, orthogonal to the first."),
      F("walls[].remove_at_s", "s", "never", 0, kInf, false, false,
        "Time at which the wall disappears (the simplest gate)."),
      T("meshes", K::TableArray, "", "", "Triangle-mesh walls from STL files (ASCII or binary)."),
      T("meshes[].file", K::String, "", "", "STL file, relative to the scenario.", true),
      T("meshes[].name", K::String, "", "the file name", "Name used in messages and output."),
      T("meshes[].material", K::String, "", "", "Material name.", true),
      F("meshes[].scale", "", "1", 0, kInf, true, false, "Factor applied to the file's coordinates first "
        "(0.001 for a file in mm)."),
      T("meshes[].rotate_deg", K::Vec3, "°", "[0, 0, 0]", "Then rotations about the x, y and z axes "
        "through the origin, in that order."),
      T("meshes[].translate_m", K::Vec3, "m", "[0, 0, 0]", "Then a translation."),
      T("meshes[].velocity_mps", K::Vec3, "m/s", "[0, 0, 0]", "Moving mesh: translation velocity from t = 0."),
      T("meshes[].rotation_axis_point_m", K::Vec3, "m", "", "Moving mesh: a point on the rotation axis "
        "(at t = 0)."),
      T("meshes[].rotation_axis", K::Vec3, "", "", "Moving mesh: direction of the rotation axis "
        "(right-hand rule)."),
      F("meshes[].angular_velocity_degps", "°/s", "", -kInf, kInf, false, false,
        "Moving mesh: constant rate about the axis, from rotation_start_s to rotation_end_s."),
      F("meshes[].rotation_start_s", "s", "0", 0, kInf, false, false, "Moving mesh: when the rotation starts."),
      F("meshes[].rotation_end_s", "s", "never", 0, kInf, false, false, "Moving mesh: when it stops."),
      T("meshes[].angle_table", K::FloatArray, "s, °", "", "Moving mesh: angle about the axis against "
        "time instead of a rate, as t0, angle0, t1, angle1, ... (piecewise linear, held outside)."),
      F("meshes[].remove_at_s", "s", "never", 0, kInf, false, false, "Time at which the mesh disappears."),
      T("flume", K::Table, "", "", "The paper's apparatus, generated as meshes (x = 0 at the toe, x "
        "downstream, z up, y across): slope, runout floor, side walls, end wall, release box and "
        "its gate."),
      T("flume.material", K::String, "", "", "Material of every board.", true),
      F("flume.slope_angle_deg", "°", num(flume.slope_angle_deg), 0, 90, true, true, "Slope angle θ."),
      F("flume.slope_length_m", "m", num(flume.slope_length_m), 0, kInf, true, false, "Length of the slope along it."),
      F("flume.floor_length_m", "m", num(flume.floor_length_m), 0, kInf, true, false, "Length of the runout floor from the toe."),
      F("flume.width_m", "m", num(flume.width_m), 0, kInf, true, false, "Distance between the side walls."),
      F("flume.side_wall_height_m", "m", num(flume.side_wall_height_m), 0, kInf, true, false, "Side walls' height above the slope and floor."),
      T("flume.slope_and_floor", K::Bool, "", yes(flume.slope_and_floor), "Generate the slope and the floor (false: an STL "
        "terrain in [[meshes]] replaces them)."),
      F("flume.box_length_m", "m", num(flume.box_length_m), 0, kInf, true, false, "Release box length along the slope."),
      F("flume.box_depth_m", "m", num(flume.box_depth_m), 0, kInf, true, false, "Release box depth normal to the slope."),
      F("flume.box_foot_height_m", "m", "flush with the top of the slope", 0, kInf, false, false,
        "H: height of the box's downstream foot (the bottom of the gate) above the floor."),
      T("flume.box_lid", K::Bool, "", yes(flume.box_lid), "Close the release box with a lid parallel to the slope."),
      T("flume.gate", K::String, "", quoted(flume.gate), "Gate normal to the slope (as the LIGGGHTS peer) or vertical.",
        false, {"normal", "vertical"}),
      T("flume.gate_opening", K::String, "", quoted(flume.gate_opening), "Swing about the hinge at its top edge, or "
        "vanish at once.", false, {"rotate", "remove"}),
      F("flume.gate_open_at_s", "s", num(flume.gate_open_at_s), 0, kInf, false, false, "When the gate starts to open."),
      F("flume.gate_open_duration_s", "s", num(flume.gate_open_duration_s), 0, kInf, true, false, "Time to swing through "
        "gate_open_angle_deg at a constant rate (90° in 0.1 s: the gate's bottom moves at 6 m/s, "
        "faster than the rock can follow, so the release is effectively instantaneous)."),
      F("flume.gate_open_angle_deg", "°", num(flume.gate_open_angle_deg), 0, 180, true, false, "How far the gate swings."),
      T("flume.end_wall", K::Bool, "", yes(flume.end_wall), "Close the floor's far end (a soil tank)."),
      F("flume.end_wall_height_m", "m", num(flume.end_wall_height_m), 0, kInf, true, false, "End wall height."),
      F("flume.mesh_size_m", "m", num(flume.mesh_size_m), 0, kInf, true, false, "Longest triangle edge of the boards."),
      T("flume.write_geometry", K::Bool, "", "true", "Write the generated geometry as flume.stl into "
        "the output folder."),
      T("analysis", K::Table, "", "", "Runout and deposition at the end of a run with [flume] or a "
        "flow line (docs/method.md has the definitions)."),
      F("analysis.bin_m", "m", "0.05", 0, kInf, true, false, "Cell size along and across the flow."),
      F("analysis.layers_threshold", "layers", "1.5", 0, kInf, true, false,
        "A cell is depositional when its thickness, in units of the mean particle size, reaches "
        "this (one layer ≈ 1, two ≈ 1.8 in close packing)."),
      F("analysis.rest_speed_mps", "m/s", "0.01", 0, kInf, true, false, "A particle slower than this is at rest."),
      T("analysis.flow_line_m", K::FloatArray, "m", "", "An STL terrain's flow line: points x, y, z "
        "downstream as a flat list (at least two); runout is measured along it in plan view."),
      T("analysis.flow_direction", K::Vec3, "", "", "Instead of flow_line_m, for any scenario: the "
        "downstream direction (its plan-view part); the flow line is straight through toe_m across the "
        "domain, and width_m defaults to the domain's width across it."),
      T("analysis.toe_m", K::Vec3, "m", "", "Flow line: the point runout is measured from."),
      T("analysis.terrain", K::String, "", "", "Flow line: name of the [[meshes]] entry that is the "
        "terrain (heights are measured above it)."),
      F("analysis.width_m", "m", "the flume's width; with flow_direction the domain's", 0, kInf, true, false,
        "Width of the band analysed across the flow."),
      T("camera", K::Table, "", "", "A virtual camera filming the flow from a flume's release, as the "
        "paper's high-speed camera through the tank's wall (docs/analysis.md, \"The camera\"): per "
        "frame the velocity field and contact forces on a grid in the flume's coordinates (camera.csv), "
        "the front (front.csv), the load on each wall (wall_loads.csv), the thrust through the "
        "slope-normal sections (sections.csv) and the dead zone (dead_zone.csv). Needs [flume]."),
      T("camera.enabled", K::Bool, "", "false", "Film the run."),
      F("camera.fps", "1/s", "500", 0, kInf, true, false, "Frames per second (the paper's camera: 500); "
        "rounded to a whole number of time steps."),
      F("camera.start_s", "s", "0", 0, kInf, false, false, "First frame, after the release."),
      F("camera.end_s", "s", "the run's end", 0, kInf, false, false, "Last frame, after the release."),
      T("camera.view", K::String, "", "\"side\"", "side: through a side wall, cells along the ground (s) "
        "and normal to it (h); top: from above, cells along s and across (y).", false, {"side", "top"}),
      T("camera.wall", K::String, "", "\"y_min\"", "Side view: the wall filmed through, at y = −W/2 "
        "(y_min) or +W/2 (y_max).", false, {"y_min", "y_max"}),
      T("camera.depth", K::String, "", "\"wall\"", "Side view: the particles a camera sees through the "
        "wall (centres within depth_m of it) or the whole width averaged.", false, {"wall", "width"}),
      F("camera.depth_m", "m", "the largest particle's size (its bounding diameter)", 0, kInf, true, false,
        "Side view with depth = \"wall\": how far behind the wall a centre is seen."),
      F("camera.cell_m", "m", "0.02", 0, kInf, true, false, "Square cells, along the flow and normal to it "
        "(or across it from above)."),
      F("camera.h_max_m", "m", "the side walls' height", 0, kInf, true, false, "Side view: the grid's extent "
        "normal to the ground."),
      T("camera.stations_s_m", K::FloatArray, "m", "[-0.5, -0.25, 0.0, 0.25, 0.5, 1.0]", "Stations along "
        "the ground (from the toe; the slope upstream, s < 0) where front.csv gives the flow thickness."),
      F("camera.front_gap_m", "m", "twice the largest particle's size", 0, kInf, true, false,
        "The continuous mass's front: the farthest centre reached from the mass's median through gaps "
        "along s no longer than this."),
      T("camera.forces", K::Bool, "", "true", "Bin contact forces on the grid per frame (camera.csv, "
        "sections.csv, wall_loads.csv)."),
      F("camera.dead_zone_speed_mps", "m/s", "0.05", 0, kInf, true, false, "A cell near the toe slower than "
        "this is still (docs/analysis.md has the reason for the default)."),
      F("camera.dead_zone_s_min_m", "m", "-0.5", -kInf, kInf, false, false, "Dead zone: the stretch near the "
        "toe searched, upstream end (along the slope, s < 0)."),
      F("camera.dead_zone_s_max_m", "m", "0.5", -kInf, kInf, false, false, "Dead zone: downstream end (on the "
        "floor)."),
      F("camera.dead_zone_hold_s", "s", "0.02", 0, kInf, false, false, "Dead zone: how long a cell must have "
        "stayed still (ten frames at 500 fps)."),
      T("output.contact_forces", K::Bool, "", "true", "With output.vtk: each snapshot's contact forces as "
        "lines from centre to contact point to centre (forces_*.vtp, forces.pvd), for force chains in "
        "ParaView."),
      T("particles", K::Table, "", "", "Particles given explicitly."),
      T("particles.csv", K::String, "", "", "CSV file (relative to the scenario) with columns "
        "x,y,z,vx,vy,vz,wx,wy,wz,radius,material."),
      T("particles.list", K::TableArray, "", "", "Particles inline."),
      T("particles.list[].position_m", K::Vec3, "m", "", "Centre.", true),
      T("particles.list[].velocity_mps", K::Vec3, "m/s", "[0, 0, 0]", "Velocity."),
      T("particles.list[].angular_velocity_radps", K::Vec3, "rad/s", "[0, 0, 0]", "Spin."),
      F("particles.list[].radius_m", "m", "", 0, kInf, true, false, "Radius.", true),
      T("particles.list[].material", K::String, "", "", "Material name.", true),
      T("particles.list[].rotation_locked", K::Bool, "", "false",
        "Keep the spin fixed (a non-rotating particle)."),
      T("clumps", K::Table, "", "", "Rock shapes: rigid clumps of overlapping spheres, by name."),
      T("clumps.*", K::Table, "", "", "One clump template (body frame: centroid at the origin, "
        "principal axes, x longest)."),
      T("clumps.*.shape", K::String, "", "\"ellipsoid\"",
        "ellipsoid: generated from axis_ratios and sphere_count; rounded_box: an angular rock, "
        "a box of axis_ratios with edges rounded by edge_radius_ratio, filled by a grid of at most "
        "sphere_count equal spheres (flat faces: it slides before it rolls); multisphere: LIGGGHTS "
        "template file (`x y z r` per line); spheres: given inline in `spheres`.",
        false, {"ellipsoid", "rounded_box", "multisphere", "spheres"}),
      T("clumps.*.axis_ratios", K::FloatArray, "", "[1.0, 0.75, 0.55]",
        "ellipsoid, rounded_box: a : b : c (major, intermediate, minor; the ellipsoid's semi-axes, "
        "the box's half extents). The default is an assumption: the paper shows its measured "
        "averages only in a figure (docs/method.md)."),
      I("clumps.*.sphere_count", "8", 1, 50,
        "ellipsoid: number of spheres (8: volume overlap 0.91 with the ellipsoid, inertia within "
        "11 %; cost grows with the count); rounded_box: the most spheres of its core and grid, "
        "27 when not given (a core of 3 and a 4 × 3 × 2 grid for the default ratios and rounding)."),
      F("clumps.*.edge_radius_ratio", "", "0.5", 0, 1, true, false,
        "rounded_box: the radius of its edges and corners (its spheres' radius) over the shortest "
        "half extent; 1 rounds the shortest axis fully. Lying on a face, the rock tips over an edge "
        "only beyond tan θ = (half the face's inner width) / (height of its centre)."),
      T("clumps.*.file", K::String, "", "", "multisphere: template file, relative to the scenario."),
      T("clumps.*.spheres", K::FloatArray, "", "", "spheres: x, y, z, r of each sphere as a flat list."),
      T("clumps.*.mass_rule", K::String, "", "\"ellipsoid\"",
        "Mass of a clump: its ellipsoid's volume × density (the paper's rule) or its own union "
        "volume × density. The inertia is the union's, scaled to that mass.",
        false, {"ellipsoid", "union"}),
      T("insert", K::TableArray, "", "", "Random insertion without overlap in a box region."),
      T("insert[].material", K::String, "", "", "Material name.", true),
      T("insert[].clump", K::String, "", "", "Insert clumps of this template (clumps.NAME) "
        "instead of spheres; sizes from class_sizes_m or class_masses_kg."),
      T("insert[].class_sizes_m", K::FloatArray, "m",
        "[0.019, 0.0225, 0.0267, 0.0316, 0.0375]",
        "Clump classes by intermediate-axis length 2b of the template's ellipsoid (the sieve "
        "size); clumps only, when class_masses_kg is not given. The default spans the paper's "
        "19-37.5 mm grading (an assumption)."),
      T("insert[].class_masses_kg", K::FloatArray, "kg", "", "Clump classes by mass."),
      T("insert[].orientation", K::String, "", "\"random\"",
        "Clump orientation: uniformly random, or the template's (body axes = world axes).",
        false, {"random", "fixed"}),
      T("insert[].region", K::String, "", "", "A named region instead of a box: the flume's release "
        "box.", false, {"release_box"}),
      T("insert[].region_min_m", K::Vec3, "m", "", "Axis-aligned region, lower corner."),
      T("insert[].region_max_m", K::Vec3, "m", "", "Axis-aligned region, upper corner."),
      T("insert[].corner_m", K::Vec3, "m", "", "Oriented region: a corner (with edges_m)."),
      T("insert[].edges_m", K::FloatArray, "m", "", "Oriented region: three edge vectors as a "
        "flat list of 9 numbers, orthogonal edges."),
      I("insert[].count", "", 1, 1e8, "Number of particles (or give mass_kg)."),
      F("insert[].mass_kg", "kg", "", 0, kInf, true, false,
        "Insert until this total mass is reached (within one particle)."),
      F("insert[].radius_m", "m", "", 0, kInf, true, false, "One radius for all."),
      F("insert[].radius_min_m", "m", "", 0, kInf, true, false, "Uniform radius distribution."),
      F("insert[].radius_max_m", "m", "", 0, kInf, true, false, "Uniform radius distribution."),
      T("insert[].radii_m", K::FloatArray, "m", "", "Discrete radius classes."),
      T("insert[].fractions", K::FloatArray, "", "equal", "Fraction of each class."),
      T("insert[].fraction_basis", K::String, "", "\"mass\"", "Fractions by mass or by number.",
        false, {"mass", "number"}),
      T("insert[].velocity_mps", K::Vec3, "m/s", "[0, 0, 0]", "Initial velocity."),
      I("insert[].seed", "1", 0, 9.007199254740992e15, "Random seed."),
      I("insert[].max_attempts", "10000", 1, 1e9, "Trials per particle before giving up."),
  };
}
}  // namespace

const Schema& scenario_schema() {
  static const Schema s{make_schema(), {"materials", "clumps"}};
  return s;
}

const KeyDecl* find_key(const std::string& p) { return scenario_schema().find(p); }

std::string schema_markdown() {
  return schema_markdown(scenario_schema(), "Scenario keys",
                         "Generated by `talus keys` from the declaration the validator uses "
                         "(src/scenario/schema.cpp). `*` is any name, `[]` any element of an array of tables.");
}

double default_number(const std::string& path) { return default_number(scenario_schema(), path); }
bool default_bool(const std::string& path) { return default_bool(scenario_schema(), path); }
std::string default_string(const std::string& path) { return default_string(scenario_schema(), path); }
std::vector<double> default_numbers(const std::string& path) { return default_numbers(scenario_schema(), path); }
Vec3 default_vec3(const std::string& path) { return default_vec3(scenario_schema(), path); }

}  // namespace talus
