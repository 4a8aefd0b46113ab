#include "io/vtk.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>

namespace talus {
namespace {

// Collects DataArray headers and their raw bytes for the appended section.
class Appended {
 public:
  template <class T>
  std::string array(const char* type, const char* name, int ncomp, const std::vector<T>& data) {
    const std::string h = fmt::format(
        R"(<DataArray type="{}" Name="{}" NumberOfComponents="{}" format="appended" offset="{}"/>)",
        type, name, ncomp, blob_.size());
    const std::uint64_t nbytes = data.size() * sizeof(T);
    put(&nbytes, sizeof nbytes);
    put(data.data(), nbytes);
    return h + "\n";
  }
  const std::string& blob() const { return blob_; }

 private:
  void put(const void* p, std::size_t n) {
    if (n) blob_.append(static_cast<const char*>(p), n);  // empty arrays have data() == nullptr
  }
  std::string blob_;
};

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> o(3 * v.size());
  if (!v.empty()) std::memcpy(o.data(), v.data(), o.size() * sizeof(double));  // never memcpy(nullptr)
  return o;
}

std::string finish(const std::string& body, const Appended& a) {
  std::string s =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n";
  s += body;
  s += "</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  s += a.blob();
  s += "\n</AppendedData>\n</VTKFile>\n";
  return s;
}

// A cloud of points, one vertex cell each: the piece around `point_data` (the PointData arrays,
// already added to `a`).
std::string point_cloud(Appended& a, const std::vector<Vec3>& x, const std::string& point_data_tag,
                        const std::string& point_data) {
  const std::size_t n = x.size();
  std::vector<std::int64_t> conn(n), offs(n);
  for (std::size_t k = 0; k < n; ++k) {
    conn[k] = static_cast<std::int64_t>(k);
    offs[k] = static_cast<std::int64_t>(k + 1);
  }
  std::string b = fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\">\n", n, n);
  b += point_data_tag + "\n" + point_data + "</PointData>\n<Points>\n";
  b += a.array("Float64", "Points", 3, flat(x));
  b += "</Points>\n<Verts>\n";
  b += a.array("Int64", "connectivity", 1, conn);
  b += a.array("Int64", "offsets", 1, offs);
  b += "</Verts>\n</Piece>\n";
  return b;
}

}  // namespace

std::string vtp_particles(const Particles& p, const Bodies& bodies,
                          const std::vector<std::uint32_t>& counts) {
  const std::size_t n = p.size();
  Appended a;
  std::vector<std::int64_t> tag(n), clump(n);
  std::vector<std::int32_t> cc(n), mat(n);
  for (std::size_t k = 0; k < n; ++k) {
    clump[k] = p.body[k] == kNoBody ? -1 : static_cast<std::int64_t>(bodies.tag[p.body[k]]);
    tag[k] = p.tag[k];
    cc[k] = static_cast<std::int32_t>(counts[k]);
    mat[k] = p.material[k];
  }
  std::string d = a.array("Float64", "velocity", 3, flat(p.v));
  d += a.array("Float64", "angular_velocity", 3, flat(p.w));
  d += a.array("Float64", "radius", 1, p.radius);
  d += a.array("Int64", "id", 1, tag);
  d += a.array("Int32", "contact_count", 1, cc);
  d += a.array("Int32", "material", 1, mat);
  d += a.array("Int64", "clump_id", 1, clump);
  return finish(point_cloud(a, p.x, "<PointData Scalars=\"radius\" Vectors=\"velocity\">", d), a);
}

std::string vtp_clumps(const Bodies& bd) {
  const std::size_t n = bd.size();
  Appended a;
  std::vector<std::int64_t> tag(n);
  std::vector<std::int32_t> shape(n), nsph(n);
  std::vector<double> quat(4 * n), mass(n);
  std::vector<Vec3> omega(n);
  for (std::size_t k = 0; k < n; ++k) {
    tag[k] = bd.tag[k];
    shape[k] = bd.shape[k];
    nsph[k] = static_cast<std::int32_t>(bd.sphere_begin[k + 1] - bd.sphere_begin[k]);
    const Quat& q = bd.q[k];
    quat[4 * k] = q.w, quat[4 * k + 1] = q.x, quat[4 * k + 2] = q.y, quat[4 * k + 3] = q.z;
    mass[k] = bd.mass[k];
    omega[k] = bd.omega_world(k);
  }
  std::string d = a.array("Float64", "velocity", 3, flat(bd.v));
  d += a.array("Float64", "angular_velocity", 3, flat(omega));
  d += a.array("Float64", "orientation_wxyz", 4, quat);
  d += a.array("Float64", "mass", 1, mass);
  d += a.array("Int64", "id", 1, tag);
  d += a.array("Int32", "class", 1, shape);
  d += a.array("Int32", "sphere_count", 1, nsph);
  return finish(point_cloud(a, bd.x, "<PointData Vectors=\"velocity\">", d), a);
}

std::string clumps_csv(const Bodies& bd) {
  std::string s = "id,class,mass_kg,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,wx_radps,wy_radps,wz_radps\n";
  for (std::size_t k = 0; k < bd.size(); ++k) {
    const Vec3 w = bd.omega_world(k);
    const Quat& q = bd.q[k];
    s += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                     bd.tag[k], bd.shape[k], bd.mass[k], bd.x[k].x, bd.x[k].y, bd.x[k].z, q.w, q.x, q.y, q.z,
                     bd.v[k].x, bd.v[k].y, bd.v[k].z, w.x, w.y, w.z);
  }
  return s;
}

std::string exit_face(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  const double past[6] = {lo.x - x.x, x.x - hi.x, lo.y - x.y, x.y - hi.y, lo.z - x.z, x.z - hi.z};
  static const char* names[6] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  int best = 0;
  for (int k = 1; k < 6; ++k)
    if (past[k] > past[best]) best = k;
  return names[best];
}

std::string lost_csv(const std::vector<ParticleLoss>& losses, const Vec3& lo, const Vec3& hi) {
  std::string s = "time_s,kind,id,mass_kg,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,face\n";
  for (const ParticleLoss& l : losses)
    s += fmt::format("{:.9g},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", l.time_s,
                     l.clump ? "clump" : "sphere", l.tag, l.mass_kg, l.x_m.x, l.x_m.y, l.x_m.z, l.v_mps.x,
                     l.v_mps.y, l.v_mps.z, exit_face(l.x_m, lo, hi));
  return s;
}

std::string vtp_walls(const std::vector<Wall>& walls, const MeshSet& meshes) {
  std::vector<Vec3> pts;
  std::vector<std::int64_t> conn, offs;
  std::vector<std::int32_t> active, part;
  std::int32_t index = 0;
  for (const Wall& w : walls) {
    ++index;
    if (w.type != WallType::Rectangle) continue;
    const Vec3 e1 = w.u1 * w.len1, e2 = w.u2 * w.len2;
    const auto base = static_cast<std::int64_t>(pts.size());
    for (const Vec3& q : {w.point, w.point + e1, w.point + e1 + e2, w.point + e2}) pts.push_back(q);
    for (int k = 0; k < 4; ++k) conn.push_back(base + k);
    offs.push_back(static_cast<std::int64_t>(conn.size()));
    active.push_back(w.active ? 1 : 0);
    part.push_back(index - 1);
  }
  // Mesh triangles at their current positions; `wall` numbers meshes after the walls.
  for (std::size_t t = 0; t < meshes.size(); ++t) {
    const auto base = static_cast<std::int64_t>(pts.size());
    pts.push_back(meshes.a[t]);
    pts.push_back(meshes.b[t]);
    pts.push_back(meshes.c[t]);
    for (int k = 0; k < 3; ++k) conn.push_back(base + k);
    offs.push_back(static_cast<std::int64_t>(conn.size()));
    active.push_back(meshes.meshes[meshes.mesh_of[t]].active ? 1 : 0);
    part.push_back(static_cast<std::int32_t>(walls.size() + meshes.mesh_of[t]));
  }
  Appended a;
  std::string b = fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">\n", pts.size(), offs.size());
  b += "<CellData>\n" + a.array("Int32", "active", 1, active) + a.array("Int32", "wall", 1, part) + "</CellData>\n";
  b += "<Points>\n" + a.array("Float64", "Points", 3, flat(pts)) + "</Points>\n";
  b += "<Polys>\n" + a.array("Int64", "connectivity", 1, conn) + a.array("Int64", "offsets", 1, offs) + "</Polys>\n";
  b += "</Piece>\n";
  return finish(b, a);
}

std::string vtp_contact_lines(const std::vector<ContactLine>& lines) {
  std::vector<Vec3> pts, force;
  std::vector<std::int64_t> conn, offs;
  std::vector<double> fn, ft, fm;
  std::vector<std::int32_t> wall;
  for (const ContactLine& l : lines) {
    const auto base = static_cast<std::int64_t>(pts.size());
    pts.push_back(l.centre_i_m);
    pts.push_back(l.point_m);
    if (!l.wall) pts.push_back(l.centre_j_m);
    for (std::int64_t k = base; k < static_cast<std::int64_t>(pts.size()); ++k) conn.push_back(k);
    offs.push_back(static_cast<std::int64_t>(conn.size()));
    const double n = dot(l.force_n, l.normal);
    force.push_back(l.force_n);
    fn.push_back(n);
    ft.push_back(norm(l.force_n - n * l.normal));
    fm.push_back(norm(l.force_n));
    wall.push_back(l.wall ? 1 : 0);
  }
  Appended a;
  std::string b = fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfLines=\"{}\">\n", pts.size(), offs.size());
  b += "<CellData Scalars=\"force_magnitude_n\" Vectors=\"force_n\">\n" + a.array("Float64", "force_n", 3, flat(force)) +
       a.array("Float64", "normal_force_n", 1, fn) + a.array("Float64", "tangential_force_n", 1, ft) +
       a.array("Float64", "force_magnitude_n", 1, fm) + a.array("Int32", "wall", 1, wall) + "</CellData>\n";
  b += "<Points>\n" + a.array("Float64", "Points", 3, flat(pts)) + "</Points>\n";
  b += "<Lines>\n" + a.array("Int64", "connectivity", 1, conn) + a.array("Int64", "offsets", 1, offs) + "</Lines>\n";
  b += "</Piece>\n";
  return finish(b, a);
}

std::string pvd_collection(const std::vector<PvdEntry>& e) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
  for (const auto& x : e)
    s += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", x.time_s, x.file);
  return s + "</Collection>\n</VTKFile>\n";
}

}  // namespace talus
