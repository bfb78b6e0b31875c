#include "model/face_model.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>

namespace mother::model {
namespace {

using capture::Status;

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

Eigen::VectorXd read_vec(const YAML::Node& n, int size, const std::string& what) {
  if (!n || !n.IsSequence() || int(n.size()) != size)
    throw std::runtime_error("'" + what + "' must be a list of " + std::to_string(size) +
                             " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = n[i].as<double>();
  return v;
}

template <int K>
std::vector<std::array<int, K>> read_cells(const YAML::Node& n, const std::string& what, int nv) {
  std::vector<std::array<int, K>> out;
  if (!n || !n.IsSequence()) throw std::runtime_error("'" + what + "' must be a list");
  for (const YAML::Node& c : n) {
    if (!c.IsSequence() || int(c.size()) != K)
      throw std::runtime_error("'" + what + "': each cell needs " + std::to_string(K) + " indices");
    std::array<int, K> a;
    for (int k = 0; k < K; ++k) {
      a[k] = c[k].as<int>();
      if (a[k] < 0 || a[k] >= nv)
        throw std::runtime_error("'" + what + "': vertex index out of range");
    }
    out.push_back(a);
  }
  return out;
}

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

Status FaceModel::load(const std::string& path, FaceModel* out) {
  FaceModel m;
  try {
    YAML::Node r = YAML::LoadFile(path);
    if (!r["format"] || r["format"].as<std::string>() != "mother-model-1")
      return Status::Error(Status::kBadInput, path + ": not a mother model file (format)");
    if (r["point_names"].as<std::vector<std::string>>() != point_names())
      return Status::Error(Status::kBadInput, path + ": point_names differ from the 64 points");
    const auto pn = r["parameter_names"].as<std::vector<std::string>>();
    if (pn.size() != kParams || !std::equal(pn.begin(), pn.end(), parameter_names().begin()))
      return Status::Error(Status::kBadInput, path + ": parameter_names differ");
    m.rigid = r["rigid"].as<std::vector<bool>>();
    if (m.rigid.size() != kPoints) throw std::runtime_error("'rigid' must have 64 entries");
    m.mean = read_vec(r["mean"], kDims, "mean");
    const YAML::Node b = r["basis"];
    if (!b || b.size() != kParams) throw std::runtime_error("'basis' must have 6 rows");
    for (int k = 0; k < kParams; ++k) m.basis.col(k) = read_vec(b[k], kDims, "basis");
    const Eigen::VectorXd sc = read_vec(r["scale"], kParams, "scale");
    const Eigen::VectorXd va = read_vec(r["variance"]["steps"], kParams, "variance.steps");
    for (int k = 0; k < kParams; ++k) m.scale[k] = sc(k), m.variance[k] = va(k);
    m.variance_total = r["variance"]["total"].as<double>();
    if (r["variance"]["imputed_values"])
      m.imputed_values = r["variance"]["imputed_values"].as<int>();
    for (const YAML::Node& p : r["postures"]) {
      PostureRecord pr;
      pr.name = p["name"].as<std::string>();
      pr.frame = p["frame"].as<int>();
      pr.params = read_vec(p["params"], kParams, "postures.params");
      m.postures.push_back(pr);
    }
    const YAML::Node t = r["topology"];
    m.topology.lip_cols = t["lip_cols"].as<int>();
    m.topology.lip_rows = t["lip_rows"].as<int>();
    const YAML::Node w = t["lip_weights"];
    m.topology.lip_weights = Eigen::MatrixXd(int(w.size()), kLipPoints);
    for (int i = 0; i < int(w.size()); ++i)
      m.topology.lip_weights.row(i) = read_vec(w[i], kLipPoints, "lip_weights").transpose();
    const int nv = m.topology.vertex_count();
    m.topology.quads = read_cells<4>(t["quads"], "quads", nv);
    m.topology.sewing = read_cells<3>(t["sewing"], "sewing", nv);
    m.topology.skin = read_cells<3>(t["skin"], "skin", nv);
    const YAML::Node j = r["jaw"];
    m.jaw.condyle_in_head = read_vec(j["condyle_in_head"], 3, "jaw.condyle_in_head");
    m.jaw.axis = read_vec(j["axis"], 3, "jaw.axis");
    m.jaw.advance_dir = read_vec(j["advance_dir"], 3, "jaw.advance_dir");
    m.jaw.rad_per_param = read_vec(j["rad_per_param"], kParams, "jaw.rad_per_param");
    m.jaw.mm_per_param = read_vec(j["mm_per_param"], kParams, "jaw.mm_per_param");
    m.jaw.lt_rest = read_vec(j["lt_rest"], 3, "jaw.lt_rest");
    m.jaw.rms_mm = j["rms_mm"].as<double>();
  } catch (const YAML::BadFile&) {
    return Status::Errno(ENOENT, path + ": cannot open");
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput, path + ": " + e.what());
  }
  *out = std::move(m);
  return Status::Ok();
}

}  // namespace mother::model
