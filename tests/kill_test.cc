// SIGKILL at any moment of `semap run`, inside its writes too, then a resume: the outputs are
// byte for byte those of a run never killed, and nothing temporary is left behind (issue 21,
// docs/reliability.md).

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "io/atomic_file.h"
#include "semap_cli.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

using testing::Semap;

// `j` without the timings that every run measures anew ("seconds", "crf_seconds",
// "vote_ms_per_frame", "ms_per_frame": {...}).
nlohmann::json WithoutTimes(nlohmann::json j) {
  if (j.is_array()) {
    for (auto& item : j) item = WithoutTimes(item);
  } else if (j.is_object()) {
    nlohmann::json kept = nlohmann::json::object();
    for (auto& [key, value] : j.items()) {
      const bool time = key.find("seconds") != std::string::npos ||
                        key.find("ms_per_frame") != std::string::npos || key.ends_with("_ms");
      if (!time) kept[key] = WithoutTimes(value);
    }
    return kept;
  }
  return j;
}

// A run's outputs: every file under the project by relative path, with its bytes; JSON files
// without their timings. The manifest is compared by each stage's cache key and output list.
std::map<std::string, std::string> Outputs(const fs::path& project) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(project)) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), project).string();
    if (relative == "manifest.json") {
      const auto manifest = nlohmann::json::parse(testing::ReadFile(entry.path()));
      for (const auto& [stage, record] : manifest["stages"].items()) {
        files["manifest.json:" + stage] = record["key"].dump() + record["outputs"].dump();
      }
    } else if (entry.path().extension() == ".json") {
      files[relative] = WithoutTimes(nlohmann::json::parse(testing::ReadFile(entry.path()))).dump();
    } else {
      files[relative] = testing::ReadFile(entry.path());
    }
  }
  return files;
}

// What a killed run leaves: staging folders and the temporary files of unfinished writes.
std::vector<std::string> Leftovers(const fs::path& project) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(project)) {
    const std::string relative = fs::relative(entry.path(), project).string();
    if (relative.starts_with(".staging") || IsAtomicTempFile(entry.path())) {
      found.push_back(relative);
    }
  }
  return found;
}

bool Killed(const testing::CommandResult& r) {
  // popen's shell reports a child killed by SIGKILL as 137, or the shell itself was killed.
  return r.exit_code == 137 || r.exit_code == -1;
}

// One small synthetic street (12 frames of 1241x376) and one run of it never killed.
class KillTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    const auto synth = Semap("synth --frames 12 --out " + Dataset());
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const auto start = std::chrono::steady_clock::now();
    const auto run = Semap("run " + Dataset() + " --out " + (*dir_ / "reference").string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    run_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    reference_ = new std::map<std::string, std::string>(Outputs(*dir_ / "reference"));
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete dir_;
  }
  static std::string Dataset() { return (*dir_ / "street").string(); }

  // Resumes `project` without a kill and checks it against the reference.
  static void ExpectResumesToTheReference(const fs::path& project) {
    const auto resumed = Semap("run " + Dataset() + " --out " + project.string());
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_EQ(Leftovers(project), std::vector<std::string>{});
    const auto outputs = Outputs(project);
    std::vector<std::string> differ;
    for (const auto& [name, bytes] : *reference_) {
      const auto it = outputs.find(name);
      if (it == outputs.end() || it->second != bytes) differ.push_back(name);
    }
    for (const auto& [name, bytes] : outputs) {
      if (!reference_->count(name)) differ.push_back(name + " (not in the reference)");
    }
    EXPECT_EQ(differ, std::vector<std::string>{}) << differ.size() << " files differ";
  }

  static testing::ScratchDir* dir_;
  static double run_seconds_;
  static std::map<std::string, std::string>* reference_;
};
testing::ScratchDir* KillTest::dir_ = nullptr;
double KillTest::run_seconds_ = 0;
std::map<std::string, std::string>* KillTest::reference_ = nullptr;

// The stage a killed run was in: the last "stage NAME:" line it printed.
std::string StageKilled(const std::string& output) {
  const std::size_t at = output.rfind("stage ");
  if (at == std::string::npos) return "(before the first stage)";
  return output.substr(at + 6, output.find(':', at) - at - 6);
}

// Killed at its 1st, 2nd, 4th, 7th... commit (io/atomic_file.cc: the temporary file written,
// not yet renamed), each run resuming the last, until a run finishes: kills land in every
// stage, the manifest's writes among them.
TEST_F(KillTest, KilledInsideWritesResumesToTheSameOutputs) {
  const fs::path project = *dir_ / "killed-in-writes";
  int kills = 0, kills_leaving_files = 0;
  std::set<std::string> stages;
  for (long at = 1; at < 1'000'000; at += at / 2 + 1) {
    const auto r = Semap("run " + Dataset() + " --out " + project.string(),
                         "SEMAP_KILL_AT_COMMIT=" + std::to_string(at) + " ");
    if (r.exit_code == 0) break;
    ASSERT_TRUE(Killed(r)) << "commit " << at << ": " << r.output;
    ++kills;
    stages.insert(StageKilled(r.output));
    kills_leaving_files += Leftovers(project).empty() ? 0 : 1;
  }
  std::string names;
  for (const std::string& s : stages) names += " " + s;
  std::printf("%d kills inside writes, %d leaving temporary files, in stages%s\n", kills,
              kills_leaving_files, names.c_str());
  // Measured: 9 kills, in check, depth, fusion, groundmap, export and before the first stage
  // (the manifest's first write), every one leaving a temporary file.
  EXPECT_GE(stages.size(), 5U);
  EXPECT_EQ(kills_leaving_files, kills);
  ExpectResumesToTheReference(project);
}

// Killed at seeded random moments within half a run's time, each run resuming the last, until
// the project is complete.
TEST_F(KillTest, KilledAtRandomMomentsResumesToTheSameOutputs) {
  const fs::path project = *dir_ / "killed-at-random";
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> moment(0.02, 0.5);
  int kills = 0;
  for (int i = 0; i < 8; ++i) {
    char prefix[64];
    std::snprintf(prefix, sizeof(prefix), "timeout -s KILL %.2f ", moment(rng) * run_seconds_);
    const auto r = Semap("run " + Dataset() + " --out " + project.string(), prefix);
    if (r.exit_code == 0) continue;  // finished before its moment: the next run reuses it all
    ASSERT_TRUE(Killed(r)) << r.output;
    ++kills;
  }
  std::printf("%d kills at random moments of a %.1f s run\n", kills, run_seconds_);
  EXPECT_GE(kills, 2);  // measured: 8 of 8; fewer when the run outpaces its moments
  ExpectResumesToTheReference(project);
}

// SIGTERM is a cancel, as Ctrl-C is: exit 130, the running stage's staging folder removed, and
// the resume as after a kill.
TEST_F(KillTest, TerminatedIsCancelledCleanly) {
  const fs::path project = *dir_ / "terminated";
  char prefix[64];
  std::snprintf(prefix, sizeof(prefix), "timeout --preserve-status -s TERM %.2f ",
                0.3 * run_seconds_);
  const auto r = Semap("run " + Dataset() + " --out " + project.string(), prefix);
  ASSERT_EQ(r.exit_code, 130) << r.output;
  EXPECT_NE(r.output.find("semap: cancelled"), std::string::npos) << r.output;
  EXPECT_EQ(Leftovers(project), std::vector<std::string>{});
  ExpectResumesToTheReference(project);
}

}  // namespace
}  // namespace semap
