// The recognition report (maps/recognition_report.*): the subset table counts
// what QueryOutcome::correctAt says, and the failure table sorts each wrong
// positive by its cause from truth_score, as the README tells a reader to.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/eval/recognition_eval.h"
#include "maps/recognition_report.h"

namespace {

using facet::eval::QueryOutcome;
using facet::eval::RecognitionDataset;

QueryOutcome positive(const std::string& subset, double score, double truth, bool pose_ok, bool in_place) {
  QueryOutcome q;
  q.subset = subset;
  q.name = subset + std::to_string(score);
  q.positive = true;
  q.in_place = in_place;
  q.model_ok = pose_ok;
  q.pose_ok = pose_ok;
  q.score = score;
  q.truth_score = truth;
  q.fchi = pose_ok ? 1 : 0;
  return q;
}

TEST(RecognitionReport, FailuresAreSortedByTheirCause) {
  RecognitionDataset d;
  d.name = "synthetic";
  d.subsets = {"unchanged", "both", "unknown"};
  d.queries.push_back(positive("unchanged", 120, 120, true, true));  // correct
  d.queries.push_back(positive("both", 140, 140, true, false));      // right pose outside its place
  d.queries.push_back(positive("both", 25, 25, true, true));         // right pose below min_score 30
  d.queries.push_back(positive("both", 70, 150, false, true));       // the truth would have won: never generated
  d.queries.push_back(positive("both", 110, 60, false, true));       // a wrong pose outscores the truth
  d.queries.push_back(positive("both", 110, std::nan(""), false, true));  // no truth score: counted as outscored
  QueryOutcome unknown;
  unknown.subset = "unknown";
  unknown.positive = false;
  d.queries.push_back(unknown);  // rejected: correct, and not a positive
  facet::eval::computeTradeoff(&d);
  const std::string md = facet::maps::recognitionTable(d, 30);
  EXPECT_NE(md.find("| both | + | + | 5 | 0 | 0.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| both | 5 | 2 | 1 | 2 |"), std::string::npos) << md;
  // Subsets without failures get no row.
  EXPECT_EQ(md.find("| unchanged | 1 |"), std::string::npos) << md;
  // No failure at all: no failure table.
  RecognitionDataset ok;
  ok.name = "synthetic";
  ok.subsets = {"unchanged"};
  ok.queries.push_back(positive("unchanged", 120, 120, true, true));
  facet::eval::computeTradeoff(&ok);
  EXPECT_EQ(facet::maps::recognitionTable(ok, 30).find("by cause"), std::string::npos);
}

}  // namespace
