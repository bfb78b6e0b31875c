#include "model/face_model.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace mother::model {
namespace {

using base::Status;

template <typename V>
void flow(YAML::Emitter& e, const V& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (const auto& x : v) e << x;
  e << YAML::EndSeq;
}
void vec(YAML::Emitter& e, const Eigen::VectorXd& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i) e << v(i);
  e << YAML::EndSeq;
}

// A model.yaml problem: the dotted key and what was expected of it.
struct KeyError : std::runtime_error {
  KeyError(const std::string& key, const std::string& what)
      : std::runtime_error("'" + key + "' " + what) {}
};

template <typename T>
T scalar(const YAML::Node& n, const std::string& key, const char* expected) {
  if (!n) throw KeyError(key, "is missing");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw KeyError(key, std::string("must be ") + expected);
  }
}

double number(const YAML::Node& n, const std::string& key) {
  const double v = scalar<double>(n, key, "a number");
  if (!std::isfinite(v)) throw KeyError(key, "must be a finite number");
  return v;
}

Eigen::VectorXd read_vec(const YAML::Node& n, int size, const std::string& what) {
  if (!n || !n.IsSequence() || int(n.size()) != size)
    throw KeyError(what, "must be a list of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) {
    v(i) = scalar<double>(n[i], what, "a list of numbers");
    if (!std::isfinite(v(i)))
      throw KeyError(what, "must be finite numbers (entry " + std::to_string(i) + " is not)");
  }
  return v;
}

template <int K>
std::vector<std::array<int, K>> read_cells(const YAML::Node& n, const std::string& what) {
  std::vector<std::array<int, K>> out;
  if (!n || !n.IsSequence()) throw KeyError(what, "must be a list");
  for (const YAML::Node& c : n) {
    if (!c.IsSequence() || int(c.size()) != K)
      throw KeyError(what, "cells need " + std::to_string(K) + " vertex indices each");
    std::array<int, K> a;
    for (int k = 0; k < K; ++k) {
      a[k] = scalar<int>(c[k], what, "lists of vertex indices");
      if (a[k] < 0) throw KeyError(what, "vertex index " + std::to_string(a[k]) + " is negative");
    }
    out.push_back(a);
  }
  return out;
}

// A unit direction within a rounding tolerance.
bool unit(const Eigen::Vector3d& v) { return v.allFinite() && std::abs(v.norm() - 1) < 1e-3; }

}  // namespace

Status FaceModel::save(const std::string& path) const {
  YAML::Emitter e;
  e.SetDoublePrecision(9);
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << "mother-model-1";
  e << YAML::Key << "units" << YAML::Value
    << "mm, head (occlusal) frame: origin upper incisors, +x forward, +y left, +z up; "
       "parameters in corpus standard deviations";
  e << YAML::Key << "point_names" << YAML::Value;
  flow(e, point_names());
  e << YAML::Key << "parameter_names" << YAML::Value;
  flow(e, parameter_names());
  e << YAML::Key << "rigid" << YAML::Value;
  flow(e, rigid);
  e << YAML::Key << "mean" << YAML::Value;
  vec(e, mean);
  e << YAML::Key << "basis" << YAML::Value << YAML::BeginSeq;
  for (int k = 0; k < kParams; ++k) vec(e, basis.col(k));
  e << YAML::EndSeq;
  e << YAML::Key << "scale" << YAML::Value;
  flow(e, scale);
  e << YAML::Key << "variance" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "steps" << YAML::Value;
  flow(e, variance);
  e << YAML::Key << "total" << YAML::Value << variance_total;
  e << YAML::Key << "imputed_values" << YAML::Value << imputed_values << YAML::EndMap;
  e << YAML::Key << "postures" << YAML::Value << YAML::BeginSeq;
  for (const PostureRecord& p : postures) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p.name << YAML::Key
      << "frame" << YAML::Value << p.frame << YAML::Key << "params" << YAML::Value;
    vec(e, p.params);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "topology" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "lip_cols" << YAML::Value << topology.lip_cols;
  e << YAML::Key << "lip_rows" << YAML::Value << topology.lip_rows;
  e << YAML::Key << "lip_weights" << YAML::Value << YAML::BeginSeq;
  for (int r = 0; r < topology.lip_weights.rows(); ++r)
    vec(e, topology.lip_weights.row(r).transpose());
  e << YAML::EndSeq;
  auto cells = [&](const char* key, const auto& list) {
    e << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (const auto& c : list) flow(e, c);
    e << YAML::EndSeq;
  };
  cells("quads", topology.quads);
  cells("sewing", topology.sewing);
  cells("skin", topology.skin);
  e << YAML::EndMap;
  e << YAML::Key << "jaw" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "condyle_in_head" << YAML::Value;
  vec(e, jaw.condyle_in_head);
  e << YAML::Key << "axis" << YAML::Value;
  vec(e, jaw.axis);
  e << YAML::Key << "advance_dir" << YAML::Value;
  vec(e, jaw.advance_dir);
  e << YAML::Key << "rad_per_param" << YAML::Value;
  vec(e, jaw.rad_per_param);
  e << YAML::Key << "mm_per_param" << YAML::Value;
  vec(e, jaw.mm_per_param);
  e << YAML::Key << "lt_rest" << YAML::Value;
  vec(e, jaw.lt_rest);
  e << YAML::Key << "rms_mm" << YAML::Value << jaw.rms_mm << YAML::EndMap;
  e << YAML::EndMap;
  std::ofstream f(path);
  f << "# mother articulatory face model (guided PCA, 6 parameters; see model/face_model.hpp)\n"
    << e.c_str() << "\n";
  f.close();
  if (!f) return Status::Errno(EIO, path + ": cannot write");
  return Status::Ok();
}

bool FaceModel::check(std::string* why) const {
  constexpr double kShareTol = 1e-6;  // shares of variance, as saved to 9 digits
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (mean.size() != kDims || !mean.allFinite())
    return bad("'mean' must be " + std::to_string(kDims) + " finite numbers");
  if (!basis.allFinite()) return bad("'basis' must be finite numbers");
  if (int(rigid.size()) != kPoints) return bad("'rigid' must have 64 entries");
  for (int k = 0; k < kParams; ++k) {
    if (!(std::isfinite(scale[k]) && scale[k] > 0))
      return bad("'scale' must be positive finite numbers (entry " + std::to_string(k) + " is " +
                 std::to_string(scale[k]) + ")");
    if (!(variance[k] >= -kShareTol && variance[k] <= 1 + kShareTol))
      return bad("'variance.steps' must be shares in 0..1 (entry " + std::to_string(k) + ")");
  }
  if (!(variance_total >= -kShareTol && variance_total <= 1 + kShareTol))
    return bad("'variance.total' must be a share in 0..1");
  if (imputed_values < 0) return bad("'variance.imputed_values' must be >= 0");
  for (size_t i = 0; i < postures.size(); ++i)
    if (!postures[i].params.allFinite())
      return bad("'postures' entry " + std::to_string(i) + ": params must be finite");
  if (!topology.check(why)) return false;
  if (!jaw.condyle_in_head.allFinite()) return bad("'jaw.condyle_in_head' must be finite");
  if (!unit(jaw.axis)) return bad("'jaw.axis' must be a unit vector");
  if (!unit(jaw.advance_dir)) return bad("'jaw.advance_dir' must be a unit vector");
  if (!jaw.rad_per_param.allFinite()) return bad("'jaw.rad_per_param' must be finite");
  if (!jaw.mm_per_param.allFinite()) return bad("'jaw.mm_per_param' must be finite");
  if (!jaw.lt_rest.allFinite()) return bad("'jaw.lt_rest' must be finite");
  if (!(jaw.rms_mm >= 0 && std::isfinite(jaw.rms_mm)))
    return bad("'jaw.rms_mm' must be a finite number >= 0");
  return true;
}

Status FaceModel::load(const std::string& path, FaceModel* out) {
  FaceModel m;
  try {
    if (std::error_code ec; std::filesystem::is_directory(path, ec))  // yaml-cpp leaks on one
      return base::Status::Error(base::Status::kBadInput, path + ": is a directory");
    YAML::Node r = YAML::LoadFile(path);
    if (!r.IsMap() || !r["format"] || !r["format"].IsScalar() ||
        r["format"].as<std::string>() != "mother-model-1")
      return Status::Error(Status::kBadInput, path + ": not a mother model file (format)");
    if (scalar<std::vector<std::string>>(r["point_names"], "point_names", "a list of names") !=
        point_names())
      return Status::Error(Status::kBadInput, path + ": point_names differ from the 64 points");
    const auto pn =
        scalar<std::vector<std::string>>(r["parameter_names"], "parameter_names", "a list");
    if (pn.size() != kParams || !std::equal(pn.begin(), pn.end(), parameter_names().begin()))
      return Status::Error(Status::kBadInput, path + ": parameter_names differ");
    m.rigid = scalar<std::vector<bool>>(r["rigid"], "rigid", "a list of booleans");
    if (m.rigid.size() != kPoints) throw KeyError("rigid", "must have 64 entries");
    m.mean = read_vec(r["mean"], kDims, "mean");
    const YAML::Node b = r["basis"];
    if (!b || !b.IsSequence() || b.size() != kParams) throw KeyError("basis", "must have 6 rows");
    for (int k = 0; k < kParams; ++k) m.basis.col(k) = read_vec(b[k], kDims, "basis");
    const Eigen::VectorXd sc = read_vec(r["scale"], kParams, "scale");
    const YAML::Node var = r["variance"];
    if (!var || !var.IsMap()) throw KeyError("variance", "must be a mapping");
    const Eigen::VectorXd va = read_vec(var["steps"], kParams, "variance.steps");
    for (int k = 0; k < kParams; ++k) m.scale[k] = sc(k), m.variance[k] = va(k);
    m.variance_total = number(var["total"], "variance.total");
    if (var["imputed_values"])
      m.imputed_values =
          scalar<int>(var["imputed_values"], "variance.imputed_values", "an integer");
    const YAML::Node postures = r["postures"];
    if (postures && !postures.IsSequence()) throw KeyError("postures", "must be a list");
    for (const YAML::Node& p : postures) {
      PostureRecord pr;
      pr.name = scalar<std::string>(p["name"], "postures.name", "a string");
      pr.frame = scalar<int>(p["frame"], "postures.frame", "an integer");
      pr.params = read_vec(p["params"], kParams, "postures.params");
      m.postures.push_back(pr);
    }
    const YAML::Node t = r["topology"];
    if (!t || !t.IsMap()) throw KeyError("topology", "must be a mapping");
    m.topology.lip_cols = scalar<int>(t["lip_cols"], "topology.lip_cols", "an integer");
    m.topology.lip_rows = scalar<int>(t["lip_rows"], "topology.lip_rows", "an integer");
    const YAML::Node w = t["lip_weights"];
    if (!w || !w.IsSequence()) throw KeyError("topology.lip_weights", "must be a list of rows");
    m.topology.lip_weights = Eigen::MatrixXd(int(w.size()), kLipPoints);
    for (int i = 0; i < int(w.size()); ++i)
      m.topology.lip_weights.row(i) =
          read_vec(w[i], kLipPoints, "topology.lip_weights").transpose();
    // Vertex ranges are Topology::check's, after the grid sizes agree (a short lip_weights
    // is then named, not the quads that index past it).
    m.topology.quads = read_cells<4>(t["quads"], "topology.quads");
    m.topology.sewing = read_cells<3>(t["sewing"], "topology.sewing");
    m.topology.skin = read_cells<3>(t["skin"], "topology.skin");
    const YAML::Node j = r["jaw"];
    if (!j || !j.IsMap()) throw KeyError("jaw", "must be a mapping");
    m.jaw.condyle_in_head = read_vec(j["condyle_in_head"], 3, "jaw.condyle_in_head");
    m.jaw.axis = read_vec(j["axis"], 3, "jaw.axis");
    m.jaw.advance_dir = read_vec(j["advance_dir"], 3, "jaw.advance_dir");
    m.jaw.rad_per_param = read_vec(j["rad_per_param"], kParams, "jaw.rad_per_param");
    m.jaw.mm_per_param = read_vec(j["mm_per_param"], kParams, "jaw.mm_per_param");
    m.jaw.lt_rest = read_vec(j["lt_rest"], 3, "jaw.lt_rest");
    m.jaw.rms_mm = number(j["rms_mm"], "jaw.rms_mm");
  } catch (const YAML::BadFile&) {
    return Status::Errno(ENOENT, path + ": cannot open");
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, path + ": " + e.what());
  }
  std::string why;
  if (!m.check(&why)) return Status::Error(Status::kBadInput, path + ": " + why);
  // Directions saved to 9 digits: unit again to the last bit.
  m.jaw.axis.normalize();
  m.jaw.advance_dir.normalize();
  *out = std::move(m);
  return Status::Ok();
}

}  // namespace mother::model
