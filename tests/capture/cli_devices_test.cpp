// `mother devices`: runs the real program and checks what users and scripts rely on.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

struct ProgramRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs MOTHER_BIN with `args`, capturing stdout and stderr. libcamera's log level is left at our
// default (the user's LIBCAMERA_LOG_LEVELS would otherwise decide what reaches stderr).
ProgramRun run_mother(const std::string& args) {
  const std::string err_path = testing::TempDir() + "/cli_devices_stderr.txt";
  const std::string cmd =
      "env -u LIBCAMERA_LOG_LEVELS " + std::string(MOTHER_BIN) + " " + args + " 2>" + err_path;
  ProgramRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

TEST(CliDevices, JsonParsesAndListsWellFormedDevices) {
  ProgramRun r = run_mother("devices --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Enumeration must not leak libcamera's INFO/WARN lines.
  EXPECT_EQ(r.err.find("INFO"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("WARN"), std::string::npos) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);  // throws (test fails) on bad JSON
  ASSERT_TRUE(j.contains("devices"));
  ASSERT_TRUE(j["devices"].is_array());
  for (const auto& d : j["devices"]) {
    for (const char* key : {"backend", "spec", "name", "bus", "driver", "error"})
      EXPECT_TRUE(d.contains(key) && d[key].is_string()) << key << " in " << d.dump();
    EXPECT_TRUE(d["backend"] == "v4l2" || d["backend"] == "libcamera") << d.dump();
    ASSERT_TRUE(d["formats"].is_array());
    for (const auto& f : d["formats"]) {
      EXPECT_EQ(f["fourcc"].get<std::string>().size(), 4u);
      for (const auto& s : f["sizes"]) {
        EXPECT_GT(s["width"].get<int>(), 0);
        EXPECT_TRUE(s["fps"].is_array());
      }
    }
    ASSERT_TRUE(d["controls"].is_array());
    for (const auto& c : d["controls"])
      for (const char* key : {"name", "type", "min", "max", "step", "default", "value", "menu"})
        EXPECT_TRUE(c.contains(key)) << key << " in " << c.dump();
  }
}

TEST(CliDevices, TextModeAgreesWithJson) {
  ProgramRun json = run_mother("devices --json");
  ProgramRun text = run_mother("devices");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  nlohmann::json j = nlohmann::json::parse(json.out);
  if (j["devices"].empty()) {
    EXPECT_EQ(text.out, "no cameras found\n");
  } else {
    for (const auto& d : j["devices"])
      EXPECT_NE(text.out.find(d["spec"].get<std::string>()), std::string::npos) << text.out;
  }
}

TEST(CliDevices, BackendFilterAndBadArguments) {
  ProgramRun r = run_mother("devices --json --backend libcamera");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Keep the document alive: iterating a member of the temporary parse() returns would read
  // freed memory (the temporary dies before the loop body runs).
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const auto& d : j.at("devices")) EXPECT_EQ(d.at("backend"), "libcamera");
  EXPECT_EQ(run_mother("devices --backend carrier-pigeon").exit_code, 2);
}

}  // namespace
