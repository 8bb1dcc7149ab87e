#include "io/snapshot.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace fluidize::io {

namespace {

static_assert(std::endian::native == std::endian::little, "snapshots are written little-endian");
constexpr char kMagic[8] = {'F', 'L', 'Z', 'S', 'N', 'A', 'P', '\n'};

// The scalar fields, by name, in one table used by both directions.
template <typename S, typename F>
void each_real(S& s, F&& f) {
  f("time_s", s.time_s);
  f("q_star", s.q_star);
  f("Q", s.Q);
  f("p_star", s.p_star);
  f("p_inlet_pa", s.p_inlet_pa);
  f("p_star_std", s.p_star_std);
  f("qk_star", s.qk_star);
  f("qk_pfv_star", s.qk_pfv_star);
  f("porosity", s.porosity);
  f("height", s.height);
  f("period_x", s.period_x);
  f("period_z", s.period_z);
  f("top", s.top);
  f("sigma0", s.sigma0);
  f("diameter", s.diameter);
  f("viscosity", s.viscosity);
  f("density", s.density);
  f("fluid_density", s.fluid_density);
  f("gravity", s.gravity);
  f("kappa0_pfv", s.kappa0_pfv);
  f("x0", s.x0);
  f("z0", s.z0);
  f("width", s.width);
  f("velocity_window_s", s.velocity_window_s);
  f("region_width", s.region_width);
  f("exclude_bottom", s.exclude_bottom);
  f("exclude_top", s.exclude_top);
}

template <typename S, typename F>
void each_array(S& s, F&& f) {
  f("position", s.position);
  f("radius", s.radius);
  f("velocity", s.velocity);
  f("mean_velocity", s.mean_velocity);
  f("mean_speed", s.mean_speed);
  f("fluid_force", s.fluid_force);
  f("mean_moment_diag", s.mean_moment_diag);
  f("mean_moment_off", s.mean_moment_off);
  f("contact_i", s.contact_i);
  f("contact_j", s.contact_j);
  f("contact_force", s.contact_force);
  f("contact_branch", s.contact_branch);
  f("contact_point", s.contact_point);
  f("pore_center", s.pore_center);
  f("pore_volume", s.pore_volume);
  f("pore_pressure", s.pore_pressure);
  f("pore_kind", s.pore_kind);
}

template <typename T> constexpr const char* dtype_of();
template <> constexpr const char* dtype_of<Vec3>() { return "<f8"; }
template <> constexpr const char* dtype_of<double>() { return "<f8"; }
template <> constexpr const char* dtype_of<std::int32_t>() { return "<i4"; }
template <typename T> constexpr int components_of() { return std::is_same_v<T, Vec3> ? 3 : 1; }
template <typename T> constexpr std::size_t item_bytes() { return std::is_same_v<T, std::int32_t> ? 4 : 8; }

bool finite_all(const std::vector<Vec3>& v) {
  for (const auto& x : v)
    if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z)) return false;
  return true;
}
bool finite_all(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}
bool finite_all(const std::vector<std::int32_t>&) { return true; }

/// Rows each array must have: N spheres, M contacts, P pores.
template <typename S>
std::size_t expected_rows(const S& s, const std::string& name) {
  if (name.rfind("contact_", 0) == 0) return s.contact_i.size();
  if (name.rfind("pore_", 0) == 0) return s.pore_center.size();
  return s.position.size();
}

}  // namespace

void write_snapshot(const std::filesystem::path& path, const Snapshot& s) {
  nlohmann::json meta;
  meta["level"] = s.level;
  meta["direction"] = s.direction;
  meta["shape"] = s.shape;
  meta["periodic_x"] = s.periodic_x;
  meta["periodic_z"] = s.periodic_z;
  each_real(s, [&](const char* name, double v) {
    if (!std::isfinite(v)) throw std::runtime_error(fmt::format("snapshot {}: {} is not finite", path.string(), name));
    meta[name] = v;
  });
  nlohmann::json arrays = nlohmann::json::object();
  std::size_t offset = 0;
  each_array(s, [&](const char* name, const auto& vec) {
    using T = typename std::decay_t<decltype(vec)>::value_type;
    if (vec.size() != expected_rows(s, name))
      throw std::runtime_error(fmt::format("snapshot {}: array {} has {} rows, expected {}", path.string(), name,
                                           vec.size(), expected_rows(s, name)));
    if (!finite_all(vec)) throw std::runtime_error(fmt::format("snapshot {}: array {} has a non-finite value", path.string(), name));
    nlohmann::json shape = components_of<T>() == 3 ? nlohmann::json::array({vec.size(), 3}) : nlohmann::json::array({vec.size()});
    arrays[name] = {{"dtype", dtype_of<T>()}, {"shape", shape}, {"offset", offset}};
    const std::size_t bytes = vec.size() * components_of<T>() * item_bytes<T>();
    offset += (bytes + 7) / 8 * 8;
  });
  nlohmann::json head = {{"format", "fluidize-snapshot"}, {"version", kSnapshotVersion}, {"meta", meta}, {"arrays", arrays}};
  std::string text = head.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  AtomicFile f(path);
  auto& out = f.stream();
  out.write(kMagic, 8);
  const std::uint64_t hlen = text.size();
  out.write(reinterpret_cast<const char*>(&hlen), 8);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  const char zeros[8] = {};
  each_array(s, [&](const char*, const auto& vec) {
    using T = typename std::decay_t<decltype(vec)>::value_type;
    const std::size_t bytes = vec.size() * components_of<T>() * item_bytes<T>();
    static_assert(sizeof(Vec3) == 24, "Vec3 is three packed doubles");
    if (bytes) out.write(reinterpret_cast<const char*>(vec.data()), static_cast<std::streamsize>(bytes));
    out.write(zeros, static_cast<std::streamsize>((8 - bytes % 8) % 8));
  });
  f.commit();
}

Snapshot read_snapshot(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input(file, "snapshot", file, "must be a readable file");
  char magic[8] = {};
  std::uint64_t hlen = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
    throw bad_input(file, "magic", "(other)", "must start with 'FLZSNAP\\n' (a fluidize snapshot)");
  if (!in.read(reinterpret_cast<char*>(&hlen), 8) || hlen > (1u << 26))
    throw bad_input(file, "header length", std::to_string(hlen), "must be a readable length below 64 MiB");
  std::string text(hlen, ' ');
  if (!in.read(text.data(), static_cast<std::streamsize>(hlen))) throw bad_input(file, "header", "(truncated)", "must be complete");
  nlohmann::json head;
  try {
    head = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw bad_input(file, "header", "(not JSON)", e.what());
  }
  if (head.value("format", "") != "fluidize-snapshot")
    throw bad_input(file, "format", head.value("format", "(missing)"), "must be \"fluidize-snapshot\"");
  if (head.value("version", 0) != kSnapshotVersion)
    throw bad_input(file, "version", std::to_string(head.value("version", 0)),
                    fmt::format("must be {} (this program's snapshot version)", kSnapshotVersion));
  const auto& meta = head["meta"];
  Snapshot s;
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!meta.contains(key)) throw bad_input(file, std::string("meta.") + key, "(missing)", "must be present");
    return meta[key];
  };
  try {
    s.level = need("level").get<int>();
    s.direction = need("direction").get<int>();
    s.shape = need("shape").get<std::string>();
    s.periodic_x = meta.value("periodic_x", true);
    s.periodic_z = meta.value("periodic_z", true);
    each_real(s, [&](const char* name, double& v) { v = need(name).get<double>(); });
  } catch (const nlohmann::json::exception& e) {
    throw bad_input(file, "meta", "(wrong type)", e.what());
  }
  const std::streamoff data_start = 16 + static_cast<std::streamoff>(hlen);
  const auto& arrays = head["arrays"];
  std::vector<std::string> order;
  each_array(s, [&](const char* name, auto& vec) {
    using T = typename std::decay_t<decltype(vec)>::value_type;
    if (!arrays.contains(name)) throw bad_input(file, std::string("arrays.") + name, "(missing)", "must be present");
    const auto& a = arrays[name];
    const std::string dt = a.value("dtype", "");
    if (dt != dtype_of<T>()) throw bad_input(file, std::string("arrays.") + name + ".dtype", dt, std::string("must be ") + dtype_of<T>());
    const auto shape = a.at("shape").get<std::vector<std::size_t>>();
    const std::size_t want = components_of<T>() == 3 ? 2 : 1;
    if (shape.size() != want || (want == 2 && shape[1] != 3))
      throw bad_input(file, std::string("arrays.") + name + ".shape", a.at("shape").dump(),
                      want == 2 ? "must be [n, 3]" : "must be [n]");
    vec.resize(shape[0]);
    const std::size_t bytes = shape[0] * components_of<T>() * item_bytes<T>();
    in.seekg(data_start + static_cast<std::streamoff>(a.at("offset").get<std::size_t>()));
    if (bytes && !in.read(reinterpret_cast<char*>(vec.data()), static_cast<std::streamsize>(bytes)))
      throw bad_input(file, std::string("arrays.") + name, "(truncated)", "must hold shape x item bytes");
  });
  each_array(s, [&](const char* name, const auto& vec) {
    if (vec.size() != expected_rows(s, name))
      throw bad_input(file, std::string("arrays.") + name, fmt::format("{} rows", vec.size()),
                      fmt::format("must have {} rows like the other arrays of its group", expected_rows(s, name)));
  });
  if (!(s.period_x > 0) || !(s.period_z > 0) || !(s.top > 0))
    throw bad_input(file, "meta.period_x/period_z/top", fmt::format("{}/{}/{}", s.period_x, s.period_z, s.top), "must be > 0");
  return s;
}

}  // namespace fluidize::io
