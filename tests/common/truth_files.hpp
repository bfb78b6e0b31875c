// tests/common/truth_files.hpp — TESTS ONLY: a simulator truth JSON as the files a user's chain
// would have made — its points and head poses as a points.json, its true rig as a rig.yaml — so
// that tests of render/, tracker/ and speech/ can run the commands on an oracle model (the
// truth's own points) without any command reading a truth file. Written once per process into a
// temporary folder.
//
//   const truth_util::TruthFiles t = truth_util::truth_files(fixture("corpus.truth.json"));
//   run("mother build-model " + t.points + " --labels L --out m.yaml");   // the oracle model
//   run("mother textures corpus.mkv --model m.yaml --rig " + t.rig + " --points " + t.points);
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include "model/eval_truth.hpp"
#include "model/points.hpp"

namespace truth_util {

struct TruthFiles {
  std::string points, rig;  // paths
};

inline TruthFiles truth_files(const std::string& truth_json) {
  static std::map<std::string, TruthFiles> cache;
  auto it = cache.find(truth_json);
  if (it != cache.end()) return it->second;
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("mother_truth_files_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string stem = fs::path(truth_json).stem().stem().string();
  TruthFiles f{(dir / (stem + ".points.json")).string(), (dir / (stem + ".rig.yaml")).string()};
  mother::model::Truth t;
  const auto s = mother::model::load_truth(truth_json, &t);
  EXPECT_TRUE(s.ok()) << s.message;
  mother::model::PointsFile pf;
  pf.rigid = t.rigid;
  for (const mother::model::TruthFrame& fr : t.frames)
    pf.frames.push_back({fr.index, "", fr.points, fr.camera_from_head});
  EXPECT_TRUE(mother::model::save_points(f.points, pf).ok());
  EXPECT_TRUE(t.rig.save(f.rig).ok());
  cache[truth_json] = f;
  return f;
}

}  // namespace truth_util
