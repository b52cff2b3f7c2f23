// One case per row of the CBBA (Choi, Brunet, How 2009, Table 1) and ACBBA (Johnson, Ponda,
// Choi, How 2010/2011, Table 1) decision tables, plus the default action for conditions no row
// covers. The expected actions are typed in from the papers' tables, independently of the
// implementation's table data, and each case is a concrete message/state pair.
#include "agent/allocation/consensus_rules.hpp"

#include <gtest/gtest.h>

#include <array>
#include <ostream>
#include <string>

namespace tacc::agent {
namespace {

constexpr int kNone = kNoAgent;

// ---------------------------------------------------------------------------------- CBBA ---
// Receiver i = 0, sender k = 1, third agents m = 2 and n = 3. s[] are the per-agent timestamps.
struct CbbaCase {
  std::string name;
  int zk;
  float yk;
  int zi;
  float yi;
  std::array<double, 4> sk;
  std::array<double, 4> si;
  Action expect;
  int row;  // 0: default
};

constexpr std::array<double, 4> kOld{1, 1, 1, 1};
constexpr std::array<double, 4> kNewM{1, 1, 5, 1};   // sender newer about m
constexpr std::array<double, 4> kNewN{1, 1, 1, 5};   // sender newer about n
constexpr std::array<double, 4> kNewMN{1, 1, 5, 5};  // sender newer about m and n

void PrintTo(const CbbaCase& c, std::ostream* os) { *os << c.name; }

class CbbaRow : public ::testing::TestWithParam<CbbaCase> {};

TEST_P(CbbaRow, ActionMatchesTable) {
  const CbbaCase& c = GetParam();
  const CbbaDecision d = decide_cbba({1, 0, c.zk, c.yk, c.zi, c.yi, c.sk, c.si});
  EXPECT_EQ(to_string(d.action), to_string(c.expect));
  EXPECT_EQ(d.row, c.row);
}

INSTANTIATE_TEST_SUITE_P(
    Table1, CbbaRow,
    ::testing::Values(
        CbbaCase{"r01_k_i_sender_higher_update", 1, 5, 0, 3, kOld, kOld, Action::kUpdate, 1},
        CbbaCase{"r01_k_i_sender_lower_leave", 1, 2, 0, 3, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r01_k_i_tie_lower_id_wins", 1, 3, 0, 3, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r02_k_k_update", 1, 2, 1, 3, kOld, kOld, Action::kUpdate, 2},
        CbbaCase{"r03_k_m_newer_m_update", 1, 2, 2, 3, kNewM, kOld, Action::kUpdate, 3},
        CbbaCase{"r03_k_m_higher_bid_update", 1, 4, 2, 3, kOld, kOld, Action::kUpdate, 3},
        CbbaCase{"r03_k_m_neither_leave", 1, 2, 2, 3, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r04_k_none_update", 1, 2, kNone, 0, kOld, kOld, Action::kUpdate, 4},
        CbbaCase{"r05_i_i_leave", 0, 3, 0, 3, kOld, kOld, Action::kLeave, 5},
        CbbaCase{"r06_i_k_reset", 0, 3, 1, 4, kOld, kOld, Action::kReset, 6},
        CbbaCase{"r07_i_m_newer_m_reset", 0, 3, 2, 4, kNewM, kOld, Action::kReset, 7},
        CbbaCase{"r07_i_m_older_leave", 0, 3, 2, 4, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r08_i_none_leave", 0, 3, kNone, 0, kOld, kOld, Action::kLeave, 8},
        CbbaCase{"r09_m_i_newer_and_higher_update", 2, 5, 0, 3, kNewM, kOld, Action::kUpdate, 9},
        CbbaCase{"r09_m_i_newer_but_lower_leave", 2, 2, 0, 3, kNewM, kOld, Action::kLeave, 0},
        CbbaCase{"r09_m_i_higher_but_older_leave", 2, 5, 0, 3, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r10_m_k_newer_update", 2, 3, 1, 4, kNewM, kOld, Action::kUpdate, 10},
        CbbaCase{"r10_m_k_otherwise_reset", 2, 3, 1, 4, kOld, kOld, Action::kReset, 10},
        CbbaCase{"r11_m_m_newer_update", 2, 3, 2, 4, kNewM, kOld, Action::kUpdate, 11},
        CbbaCase{"r11_m_m_older_leave", 2, 3, 2, 4, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r12_m_n_newer_m_and_n_update", 2, 2, 3, 4, kNewMN, kOld, Action::kUpdate, 12},
        CbbaCase{"r12_m_n_newer_m_higher_update", 2, 5, 3, 4, kNewM, kOld, Action::kUpdate, 12},
        CbbaCase{"r12_m_n_newer_n_receiver_newer_m_reset",
                 2,
                 2,
                 3,
                 4,
                 {1, 1, 1, 5},
                 {1, 1, 5, 1},
                 Action::kReset,
                 12},
        CbbaCase{"r12_m_n_newer_m_lower_leave", 2, 2, 3, 4, kNewM, kOld, Action::kLeave, 0},
        CbbaCase{"r12_m_n_only_newer_n_same_m_leave", 2, 2, 3, 4, kNewN, kOld, Action::kLeave, 0},
        CbbaCase{"r13_m_none_newer_update", 2, 3, kNone, 0, kNewM, kOld, Action::kUpdate, 13},
        CbbaCase{"r13_m_none_older_leave", 2, 3, kNone, 0, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r14_none_i_leave", kNone, 0, 0, 3, kOld, kOld, Action::kLeave, 14},
        CbbaCase{"r15_none_k_update", kNone, 0, 1, 3, kOld, kOld, Action::kUpdate, 15},
        CbbaCase{"r16_none_m_newer_update", kNone, 0, 2, 3, kNewM, kOld, Action::kUpdate, 16},
        CbbaCase{"r16_none_m_older_leave", kNone, 0, 2, 3, kOld, kOld, Action::kLeave, 0},
        CbbaCase{"r17_none_none_leave", kNone, 0, kNone, 0, kOld, kOld, Action::kLeave, 17}),
    [](const auto& test) { return test.param.name; });

TEST(CbbaTable, EveryRowIsCovered) {
  // Rows 1..17 appear in the table data, in order.
  int expected = 1;
  for (const CbbaRule& r : cbba_table()) {
    EXPECT_TRUE(r.row == expected || r.row == expected + 1) << r.row;
    expected = r.row;
  }
  EXPECT_EQ(expected, 17);
}

// --------------------------------------------------------------------------------- ACBBA ---
// Receiver i = 2, sender k = 0, third agents m = 1 and n = 3 (k and m have lower ids than i so
// that the tie-break rows 2 and 18 can fire). Beliefs are (winner, bid, time).
struct AcbbaCase {
  std::string name;
  TaskBelief k;
  TaskBelief i;
  Action expect;
  Rebroadcast rebroadcast;
  int row;
  AcbbaRules rules = AcbbaRules::kPaper;
};

constexpr int K = 0, I = 2, M = 1, N = 3;
constexpr TaskBelief kEmpty{kNone, 0, 0};

void PrintTo(const AcbbaCase& c, std::ostream* os) { *os << c.name; }

class AcbbaRow : public ::testing::TestWithParam<AcbbaCase> {};

TEST_P(AcbbaRow, ActionAndRebroadcastMatchTable) {
  const AcbbaCase& c = GetParam();
  const AcbbaDecision d = decide_acbba({K, I, c.k, c.i}, c.rules);
  EXPECT_EQ(to_string(d.action), to_string(c.expect));
  EXPECT_EQ(to_string(d.rebroadcast), to_string(c.rebroadcast));
  EXPECT_EQ(d.row, c.row);
}

using A = Action;
using R = Rebroadcast;
INSTANTIATE_TEST_SUITE_P(
    Table1, AcbbaRow,
    ::testing::Values(
        AcbbaCase{"r01_k_i_higher", {K, 5, 10}, {I, 3, 8}, A::kUpdate, R::kSender, 1},
        AcbbaCase{"r02_k_i_tie_sender_lower_id", {K, 3, 10}, {I, 3, 8}, A::kUpdate, R::kSender, 2},
        AcbbaCase{"r03_k_i_lower", {K, 2, 10}, {I, 3, 8}, A::kUpdateTime, R::kOwn, 3},
        AcbbaCase{"r04_k_k_newer", {K, 3, 10}, {K, 4, 8}, A::kUpdate, R::kSender, 4},
        AcbbaCase{"r05_k_k_same_time", {K, 3, 10}, {K, 3, 10}, A::kLeave, R::kNone, 5},
        AcbbaCase{"r06_k_k_older", {K, 3, 8}, {K, 4, 10}, A::kLeave, R::kNone, 6},
        AcbbaCase{"r07_k_m_higher_not_older", {K, 5, 10}, {M, 3, 8}, A::kUpdate, R::kSender, 7},
        AcbbaCase{"r07_k_m_higher_same_time", {K, 5, 8}, {M, 3, 8}, A::kUpdate, R::kSender, 7},
        AcbbaCase{"r08_k_m_lower_not_newer", {K, 2, 8}, {M, 3, 10}, A::kLeave, R::kOwn, 8},
        AcbbaCase{"r09_k_m_equal", {K, 3, 5}, {M, 3, 5}, A::kLeave, R::kOwn, 9},
        AcbbaCase{"r10_k_m_lower_newer", {K, 2, 10}, {M, 3, 8}, A::kUpdate, R::kSender, 10},
        AcbbaCase{"r11_k_m_higher_older", {K, 5, 8}, {M, 3, 10}, A::kUpdate, R::kSender, 11},
        AcbbaCase{"r12_k_none", {K, 3, 10}, kEmpty, A::kUpdate, R::kSender, 12},
        AcbbaCase{"r13_i_i_same_time", {I, 3, 10}, {I, 3, 10}, A::kLeave, R::kNone, 13},
        AcbbaCase{"r13_i_i_other_time_default", {I, 3, 9}, {I, 3, 10}, A::kLeave, R::kOwn, 0},
        AcbbaCase{"r14_i_k_reset", {I, 3, 10}, {K, 4, 9}, A::kReset, R::kEmptyNow, 14},
        AcbbaCase{"r15_i_m_leave", {I, 3, 10}, {M, 4, 9}, A::kLeave, R::kOwn, 15},
        AcbbaCase{"r16_i_none_leave_empty", {I, 3, 10}, kEmpty, A::kLeave, R::kEmptyNow, 16},
        AcbbaCase{"r17_m_i_higher", {M, 5, 10}, {I, 3, 8}, A::kUpdate, R::kSender, 17},
        AcbbaCase{"r18_m_i_tie_m_lower_id", {M, 3, 10}, {I, 3, 8}, A::kUpdate, R::kSender, 18},
        AcbbaCase{"r19_m_i_lower", {M, 2, 10}, {I, 3, 8}, A::kUpdateTime, R::kOwn, 19},
        AcbbaCase{"r20_m_k", {M, 3, 10}, {K, 4, 9}, A::kUpdate, R::kSender, 20},
        AcbbaCase{"r21_m_m_newer", {M, 3, 10}, {M, 3, 8}, A::kUpdate, R::kSender, 21},
        AcbbaCase{"r22_m_m_same_time", {M, 3, 10}, {M, 3, 10}, A::kLeave, R::kNone, 22},
        AcbbaCase{"r23_m_m_older", {M, 3, 8}, {M, 3, 10}, A::kLeave, R::kOwn, 23},
        AcbbaCase{"r24_m_n_higher_not_older", {M, 5, 10}, {N, 3, 8}, A::kUpdate, R::kSender, 24},
        AcbbaCase{"r25_m_n_lower_not_newer", {M, 2, 8}, {N, 3, 10}, A::kLeave, R::kOwn, 25},
        AcbbaCase{"r26_m_n_lower_newer", {M, 2, 10}, {N, 3, 8}, A::kUpdate, R::kSender, 26},
        AcbbaCase{"r27_m_n_higher_older", {M, 5, 8}, {N, 3, 10}, A::kLeave, R::kOwn, 27},
        AcbbaCase{"r27_m_n_tie_paper_default", {M, 3, 8}, {N, 3, 10}, A::kLeave, R::kOwn, 0},
        AcbbaCase{"r28_m_none", {M, 3, 10}, kEmpty, A::kUpdate, R::kSender, 28},
        AcbbaCase{"r29_none_i", {kNone, 0, 10}, {I, 3, 8}, A::kLeave, R::kOwn, 29},
        AcbbaCase{"r30_none_k", {kNone, 0, 10}, {K, 3, 8}, A::kUpdate, R::kSender, 30},
        AcbbaCase{"r31_none_m_newer", {kNone, 0, 10}, {M, 3, 8}, A::kUpdate, R::kSender, 31},
        AcbbaCase{"r31_none_m_older_default", {kNone, 0, 8}, {M, 3, 10}, A::kLeave, R::kOwn, 0},
        AcbbaCase{"r32_none_none", kEmpty, kEmpty, A::kLeave, R::kNone, 32},
        // The total-order table version: equal bids go to the lower id in every row.
        AcbbaCase{"total_order_r09_tie_goes_to_lower_id",
                  {K, 3, 5},
                  {M, 3, 5},
                  A::kUpdate,
                  R::kSender,
                  7,
                  AcbbaRules::kTotalOrder},
        AcbbaCase{"total_order_m_n_tie_goes_to_lower_id",
                  {M, 3, 10},
                  {N, 3, 8},
                  A::kUpdate,
                  R::kSender,
                  24,
                  AcbbaRules::kTotalOrder},
        AcbbaCase{"total_order_m_n_tie_lower_id_older",
                  {M, 3, 8},
                  {N, 3, 10},
                  A::kLeave,
                  R::kOwn,
                  27,
                  AcbbaRules::kTotalOrder},
        AcbbaCase{"total_order_r02_folds_into_r01",
                  {K, 3, 10},
                  {I, 3, 8},
                  A::kUpdate,
                  R::kSender,
                  1,
                  AcbbaRules::kTotalOrder}),
    [](const auto& test) { return test.param.name; });

TEST(AcbbaTable, HasThe32RowsInOrder) {
  int expected = 1;
  for (const AcbbaRule& r : acbba_table()) EXPECT_EQ(r.row, expected++);
  EXPECT_EQ(expected, 33);
}

// The indexed, short-cut decision equals a plain scan of the table on random belief pairs
// drawn from a small alphabet (so that equalities of every kind occur often).
TEST(AcbbaTable, FastDecisionEqualsTheTableScan) {
  uint64_t x = 12345;
  auto next = [&](int n) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<int>((x >> 33) % n);
  };
  for (int iter = 0; iter < 200000; ++iter) {
    auto belief = [&] {
      const int w = next(5) - 1;  // -1 (none) .. 3
      return TaskBelief{w, w < 0 ? 0.0f : static_cast<float>(1 + next(3)),
                        static_cast<Tick>(next(4))};
    };
    const AcbbaView v{K, I, belief(), belief()};
    for (auto rules : {AcbbaRules::kPaper, AcbbaRules::kTotalOrder})
      for (Tick eps : {Tick{0}, Tick{1}}) {
        const auto a = decide_acbba(v, rules, eps), b = decide_acbba_by_scan(v, rules, eps);
        ASSERT_EQ(a.row, b.row) << iter;
        ASSERT_EQ(a.action, b.action);
        ASSERT_EQ(a.rebroadcast, b.rebroadcast);
      }
  }
}

TEST(AcbbaTime, EpsilonMakesNearTimesTheSame) {
  const AcbbaDecision d = decide_acbba({K, I, {K, 3, 10}, {K, 3, 9}}, AcbbaRules::kPaper, 1);
  EXPECT_EQ(d.row, 5);  // |10 - 9| <= epsilon = 1: same information
}

TEST(Classify, DistinguishesTheSameThirdAgentFromAFourth) {
  EXPECT_EQ(classify(1, 1, 0, 2).receiver_view, Who::kOther);
  EXPECT_EQ(classify(1, 3, 0, 2).receiver_view, Who::kFourth);
  EXPECT_EQ(classify(kNone, 3, 0, 2).receiver_view, Who::kOther);
  EXPECT_EQ(classify(0, 2, 0, 2).sender_view, Who::kSender);
}

}  // namespace
}  // namespace tacc::agent
