#include "trainer/eval/matrix.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

// A folder with the SAR scenario, a copy of it without the safety floor, and a matrix file.
class MatrixFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_matrix_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "variants");
    auto sar = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                         "/launch/scenarios/sar_10uav_20tasks.json");
    ASSERT_TRUE(sar.ok());
    write(dir_ / "variants/sar.json", to_json_file_text(*sar));
    sar->mutable_nodes()->set_floor_rounds(0);
    write(dir_ / "variants/sar_nofloor.json", to_json_file_text(*sar));
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  std::string matrix(const std::string& body) {
    const fs::path p = dir_ / "matrix.json";
    write(p, body);
    return p.string();
  }
  fs::path dir_;
};

const char* kTwoVariants = R"({"name": "t", "seeds": "1-3", "gates": ["random:0", "event"],
  "variants": [{"name": "sar", "scenario": "variants/sar.json"},
               {"name": "sar_nofloor", "scenario": "variants/sar_nofloor.json"}]})";

TEST_F(MatrixFiles, EveryRowIsJudgedAgainstTheEventGateAndAcbbaOnTheSameSeeds) {
  auto spec = load_matrix(matrix(kTwoVariants));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_EQ(spec->gates.size(), 3u);  // the references first, event not repeated
  EXPECT_EQ(spec->gates[0].name, "acbba");
  EXPECT_EQ(spec->gates[1].name, "event");
  EXPECT_EQ(spec->gates[2].name, "random:0");
  std::vector<MatrixEpisode> episodes;
  const idl::MatrixResult r = run_matrix(*spec, 2, &episodes);
  ASSERT_EQ(r.rows_size(), 6);
  ASSERT_EQ(r.floors_size(), 2);
  EXPECT_EQ(episodes.size(), 2u * 4u * 3u);  // variants x (gates + floor) x seeds
  for (const idl::MatrixRow& row : r.rows()) {
    EXPECT_EQ(row.episodes(), 3);
    if (row.gate() == "event") {
      EXPECT_EQ(row.convergence_frames().change_vs_event_pct(), 0.0);
      EXPECT_EQ(row.overhead_bytes_per_frame().change_vs_event_pct(), 0.0);
    }
    if (row.gate() == "acbba") {
      EXPECT_EQ(row.overhead_bytes_per_frame().change_vs_acbba_pct(), 0.0);
    }
    EXPECT_DOUBLE_EQ(row.frames_above_floor(),
                     row.convergence_frames().mean() - row.floor_convergence_frames());
  }
  // A gate that never transmits: with the floor its held-back messages still go out (too late
  // for SAR's 136 frames); without it nothing goes out. The episodes are censored, named, and
  // their t* is the episode length.
  const idl::MatrixRow& floored = r.rows(2);
  const idl::MatrixRow& censored = r.rows(5);
  ASSERT_EQ(floored.variant(), "sar");
  ASSERT_EQ(censored.variant(), "sar_nofloor");
  ASSERT_EQ(censored.gate(), "random:0");
  EXPECT_GT(floored.overhead_bytes_per_frame().mean(), 0.0);
  EXPECT_EQ(censored.overhead_bytes_per_frame().mean(), 0.0);
  EXPECT_EQ(censored.converged_episodes(), 0);
  EXPECT_EQ(censored.censored_seeds_size(), 3);
  EXPECT_EQ(censored.convergence_frames().mean(), 136.0);
  EXPECT_NE(matrix_markdown(r).find("| sar_nofloor | random:0 | 0/3 | >= 136.0"), std::string::npos)
      << matrix_markdown(r);
  // Where the bytes go: each episode's two phases add up to its eq. 20 (136 frames); a censored
  // episode is all "before"; the rows are means over the episodes with such frames.
  for (const MatrixEpisode& e : episodes) {
    ASSERT_GE(e.bytes_per_frame_before_convergence, e.converged ? -1.0 : 0.0) << e.gate;
    if (!e.converged) {
      EXPECT_EQ(e.bytes_per_frame_after_convergence, -1.0);
      EXPECT_NEAR(e.bytes_per_frame_before_convergence, e.bytes_per_frame, 1e-9);
      continue;
    }
    const int before = e.convergence_frame - 1, after = 136 - e.convergence_frame + 1;
    EXPECT_NEAR(std::max(0.0, e.bytes_per_frame_before_convergence) * before +
                    e.bytes_per_frame_after_convergence * after,
                e.bytes_per_frame * 136, 1e-6)
        << e.variant << " " << e.gate << " " << e.seed;
  }
  EXPECT_EQ(censored.episodes_before_convergence(), 3);
  EXPECT_EQ(censored.episodes_after_convergence(), 0);
  ASSERT_EQ(floored.converged_episodes(), 0);  // below: a censored row's split
  EXPECT_EQ(floored.episodes_after_convergence(), 0);
  EXPECT_NEAR(floored.bytes_per_frame_before_convergence().mean(),
              floored.overhead_bytes_per_frame().mean(), 1e-9);  // censored: all before
  for (const idl::MatrixRow& row : r.rows()) {
    if (row.gate() == "event") {
      ASSERT_EQ(row.converged_episodes(), 3);
      EXPECT_EQ(row.episodes_after_convergence(), 3);
      EXPECT_GT(row.bytes_per_frame_after_convergence().mean(), 0.0);
      // While conflicts remain the event gate sends more per frame than once they are gone.
      EXPECT_GT(row.bytes_per_frame_before_convergence().mean(),
                row.bytes_per_frame_after_convergence().mean());
      EXPECT_EQ(row.bytes_per_frame_after_convergence().change_vs_event_pct(), 0.0);
    }
  }
  const std::string phases = phases_markdown(r);
  EXPECT_NE(phases.find("| sar_nofloor | random:0 | 0 +- 0 | "), std::string::npos) << phases;
  EXPECT_NE(phases.find(" | - | - | 0 |"), std::string::npos) << phases;
  // The floor: the protocol's own traffic on an ideal medium is no slower than any gate here.
  for (const idl::MatrixRow& row : r.rows())
    EXPECT_LE(row.floor_convergence_frames(), row.convergence_frames().mean())
        << row.variant() << " " << row.gate();
  EXPECT_EQ(r.floors(0).converged_episodes(), 3);
}

// A change is defined only against a baseline with values and a mean other than 0; the tables
// print "-" and matrix.csv an empty cell where it is not (e.g. a phase the event gate never
// reached), never "+0.0%".
TEST(MatrixStat, NoChangeAgainstABaselineWithoutValuesOrWithAMeanOfZero) {
  const idl::MatrixStat both = matrix_stat({2.0, 4.0}, {4.0, 4.0}, {1.0, 3.0});
  EXPECT_DOUBLE_EQ(both.mean(), 3.0);
  ASSERT_TRUE(both.has_change_vs_event_pct());
  EXPECT_DOUBLE_EQ(both.change_vs_event_pct(), -25.0);
  ASSERT_TRUE(both.has_change_vs_acbba_pct());
  EXPECT_DOUBLE_EQ(both.change_vs_acbba_pct(), 50.0);
  const idl::MatrixStat none = matrix_stat({2.0, 4.0}, {}, {0.0, 0.0});
  EXPECT_FALSE(none.has_change_vs_event_pct());
  EXPECT_FALSE(none.has_change_vs_acbba_pct());
  const idl::MatrixStat same = matrix_stat({4.0}, {4.0}, {4.0});  // a real +0.0% stays
  ASSERT_TRUE(same.has_change_vs_event_pct());
  EXPECT_EQ(same.change_vs_event_pct(), 0.0);

  idl::MatrixResult r;
  idl::MatrixRow& row = *r.add_rows();
  row.set_variant("v");
  row.set_gate("g");
  row.set_episodes(2);
  *row.mutable_bytes_per_frame_before_convergence() = both;
  row.set_episodes_before_convergence(2);
  *row.mutable_bytes_per_frame_after_convergence() = none;
  row.set_episodes_after_convergence(2);
  const std::string phases = phases_markdown(r);
  EXPECT_NE(phases.find("| v | g | 3 +- 13 | -25.0% | 2 | 3 +- 13 | - | 2 |"), std::string::npos)
      << phases;
  EXPECT_EQ(matrix_markdown(r).find("+0.0%"), std::string::npos) << matrix_markdown(r);
  EXPECT_EQ(to_json_file_text(none).find("change_vs"), std::string::npos)
      << to_json_file_text(none);
}

TEST(MatrixCsv, AFieldWithACommaOrAQuoteIsQuoted) {
  EXPECT_EQ(csv_field("policy:a.pb"), "policy:a.pb");
  EXPECT_EQ(csv_field("ensemble:a.pb,b.pb"), "\"ensemble:a.pb,b.pb\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
}

TEST_F(MatrixFiles, ThreadsDoNotChangeTheResultAndTheFilesAreWritten) {
  auto spec = load_matrix(matrix(kTwoVariants));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  std::vector<MatrixEpisode> e1, e2;
  const idl::MatrixResult one = run_matrix(*spec, 1, &e1), two = run_matrix(*spec, 2, &e2);
  EXPECT_EQ(one.SerializeAsString(), two.SerializeAsString());
  ASSERT_TRUE(write_matrix(dir_ / "out", two, e2).ok());
  for (const char* f : {"matrix.json", "matrix.csv", "matrix.md", "episodes.csv"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / f)) << f;
  idl::MatrixResult back;
  ASSERT_TRUE(read_json_file((dir_ / "out/matrix.json").string(), &back));
  EXPECT_EQ(back.rows_size(), 6);
  // The CSV files keep their first columns and add the two phases after them.
  std::ifstream csv(dir_ / "out/matrix.csv"), ep(dir_ / "out/episodes.csv");
  std::string header, ep_header;
  std::getline(csv, header);
  std::getline(ep, ep_header);
  EXPECT_EQ(header.rfind("variant,gate,episodes,converged,censored_seeds,tstar_frames,", 0), 0u);
  EXPECT_NE(header.find(",conflict_vs_acbba_pct,bytes_before_tstar,before_ci95,"),
            std::string::npos);
  EXPECT_EQ(ep_header,
            "variant,gate,seed,converged,convergence_frame,bytes_per_frame,mean_conflict_ratio,"
            "bytes_before_tstar,bytes_after_tstar");
}

TEST_F(MatrixFiles, TheIdealMediumDeliversEveryMessageOfTheProtocol) {
  auto sar = agent::load_scenario_file((dir_ / "variants/sar.json").string());
  ASSERT_TRUE(sar.ok());
  const idl::Scenario ideal = ideal_medium(*sar);
  auto resolved = agent::resolve_scenario(ideal, 1);
  ASSERT_TRUE(resolved.ok()) << resolved.error().message;
  EXPECT_EQ(resolved->num_agents(), 10);
  EXPECT_TRUE(resolved->interference_zones.empty());
  EXPECT_EQ(resolved->channel.outage.p_good_to_bad, 0.0);
  EXPECT_EQ(resolved->nodes.compute_frames_min, 1);
  EXPECT_EQ(resolved->nodes.compute_frames_max, 3);
}

// "threshold:T:policy:FILE" is the policy greedy at P(transmit) > T: its output bias moved.
TEST_F(MatrixFiles, AThresholdGateIsThePolicyWithItsBiasMoved) {
  const std::string file = std::string(TACC_SOURCE_DIR) + "/launch/policies/tacc_general2.pb";
  auto spec = load_matrix(matrix(R"({"name": "t", "seeds": "1-2", "gates": ["policy:)" + file +
                                 R"(", "threshold:0.2:policy:)" + file + R"("],
    "variants": [{"name": "sar", "scenario": "variants/sar.json"}]})"));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_EQ(spec->gates.size(), 4u);
  const Eigen::VectorXd& plain = spec->gates[2].gate.policy->actor().parameters();
  const Eigen::VectorXd& moved = spec->gates[3].gate.policy->actor().parameters();
  EXPECT_EQ(spec->gates[3].name, "threshold:0.2:policy:" + file);
  EXPECT_TRUE(spec->gates[3].gate.greedy);
  EXPECT_NEAR(moved(moved.size() - 1) - plain(plain.size() - 1), std::log(0.8 / 0.2), 1e-12);
}

// "ensemble:FILE,FILE" is the ensemble of those policies, "news-fits:GATE" the gate with the rule.
TEST_F(MatrixFiles, EnsembleAndNewsFitsGatesAreBuiltFromTheirFiles) {
  const std::string dir = std::string(TACC_SOURCE_DIR) + "/launch/policies/";
  const std::string a = dir + "tacc_general7.pb", b = dir + "tacc_general8.pb";
  auto spec = load_matrix(matrix(R"({"name": "e", "seeds": "1-2", "gates": ["ensemble:)" + a +
                                 "," + b + R"(", "news-fits:ensemble:)" + a + "," + b +
                                 R"(", "news-fits:policy:)" + b + R"("],
    "variants": [{"name": "sar", "scenario": "variants/sar.json"}]})"));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_EQ(spec->gates.size(), 5u);
  const auto& ensemble = *spec->gates[2].gate.policy;
  EXPECT_EQ(ensemble.ensemble_size(), 2);
  EXPECT_FALSE(ensemble.news_fits());
  EXPECT_TRUE(spec->gates[2].gate.greedy);
  EXPECT_EQ(spec->gates[3].gate.policy->ensemble_size(), 2);
  EXPECT_TRUE(spec->gates[3].gate.policy->news_fits());
  EXPECT_FALSE(spec->gates[4].gate.policy->is_ensemble());
  EXPECT_TRUE(spec->gates[4].gate.policy->news_fits());
  auto seven = agent::GatePolicy::load(a), eight = agent::GatePolicy::load(b);
  ASSERT_TRUE(seven.ok() && eight.ok());
  const agent::Observation o = agent::Observation::Constant(0.25);
  EXPECT_NEAR(ensemble.transmit_probability(o),
              (seven->transmit_probability(o) + eight->transmit_probability(o)) / 2, 1e-6);
  for (const std::string& bad : {std::string("news-fits:event"), "ensemble:" + a,
                                 "ensemble:" + a + ",missing.pb"}) {
    auto r = load_matrix(matrix(R"({"gates": [")" + bad +
                                R"("], "variants": [{"name": "a", "scenario": "variants/sar.json"}]})"));
    EXPECT_FALSE(r.ok()) << bad;
  }
}

// Every matrix file shipped in launch/scenarios loads: its scenarios and policies are where it
// says.
TEST(ShippedMatrices, EveryOneLoads) {
  int files = 0;
  for (const auto& entry :
       fs::directory_iterator(std::string(TACC_SOURCE_DIR) + "/launch/scenarios")) {
    const std::string name = entry.path().filename().string();
    if (name.find("matrix") == std::string::npos || entry.path().extension() != ".json") continue;
    ++files;
    auto spec = load_matrix(entry.path().string());
    EXPECT_TRUE(spec.ok()) << name << ": " << spec.error().message;
  }
  EXPECT_GE(files, 8);
}

TEST_F(MatrixFiles, BadMatrixFilesAreRefusedWithWhatIsWrong) {
  struct Case {
    std::string body;
    Code code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"{", Code::kInvalidArgument, "not an EvalMatrix in JSON"},
      {R"({"variants": []})", Code::kInvalidArgument, "variants: must list at least one"},
      {R"({"seeds": "5-2", "variants": [{"name": "a", "scenario": "variants/sar.json"}]})",
       Code::kInvalidArgument, "seeds: must be A-B"},
      {R"({"variants": [{"name": "a", "scenario": "variants/sar.json"},
                        {"name": "a", "scenario": "variants/sar.json"}]})",
       Code::kInvalidArgument, "variants[1].name: 'a' appears twice"},
      {R"({"variants": [{"name": "a", "scenario": "variants/none.json"}]})", Code::kNotFound,
       "variants[0]"},
      {R"({"gates": ["sometimes"], "variants": [{"name": "a", "scenario": "variants/sar.json"}]})",
       Code::kInvalidArgument, "gate 'sometimes'"},
      {R"({"gates": ["threshold:1.5:policy:p.pb"], "variants": [{"name": "a", "scenario": "variants/sar.json"}]})",
       Code::kInvalidArgument, "must be threshold:T:policy:FILE"},
      {R"({"gates": ["threshold:0.3:event"], "variants": [{"name": "a", "scenario": "variants/sar.json"}]})",
       Code::kInvalidArgument, "must be threshold:T:policy:FILE"},
  };
  for (const Case& c : cases) {
    auto r = load_matrix(matrix(c.body));
    ASSERT_FALSE(r.ok()) << c.body;
    EXPECT_EQ(r.error().code, c.code) << c.body << ": " << r.error().message;
    EXPECT_NE(r.error().message.find(c.message), std::string::npos) << r.error().message;
  }
  auto missing = load_matrix((dir_ / "nothing.json").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, Code::kNotFound);
}

}  // namespace
}  // namespace tacc::trainer
