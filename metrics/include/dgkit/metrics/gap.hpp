#pragma once
// The domain gap (docs/dgeval.md, "plot gap"): per method, each test domain's metric divided by
// the method's metric on the in-domain (reference) environment, with 95 % intervals from the
// seed-and-block bootstrap of compare (bootstrap.hpp). Paired where the drives are: a domain
// whose every scored frame is a scored frame (same sequence name and index) of the method's run
// on the reference is resampled with the same blocks and seeds for both parts of the ratio.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dgkit/metrics/compare.hpp"

namespace dgkit::metrics {

// A method's ratio on a domain.
struct GapCell {
  double ratio = Metrics::kNaN;
  Interval ci;
  // Every frame of the domain is a frame of the reference (paired: the ratio of the same frames,
  // resampled together); else the two parts are resampled independently.
  bool paired = false;
  std::int64_t frames = 0;            // frames of the numerator (paired: of both parts)
  std::int64_t reference_frames = 0;  // frames of the denominator
  int seeds = 1;                      // seeds of the domain's run
  bool same_seeds = false;            // paired, and seeds drawn together (as many on both runs)
};

// A method's ratio minus the reference method's (--vs) on a domain, both on the frames both
// methods scored (paired between the methods: the same resampled frames).
struct GapDiff {
  double value = Metrics::kNaN;
  Interval ci;
  std::int64_t frames = 0;  // domain frames in common
  bool paired = false;      // both methods' ratios are paired (GapCell::paired)
  bool excludes_zero() const { return ci.lo > 0 || ci.hi < 0; }
};

struct GapTable {
  std::string metric;                                            // a kTableMetrics name
  std::string reference;                                         // the in-domain environment
  std::vector<std::string> methods;                              // in order of first appearance
  std::vector<std::string> domains;                              // sorted test domains, the reference left out
  std::map<std::pair<std::string, std::string>, GapCell> cells;  // (method, domain)
  std::string vs;                                                // the reference method of diffs ("" none)
  std::map<std::pair<std::string, std::string>, GapDiff> diffs;  // (method, domain), method != vs
  std::string interval;                                          // how the intervals were drawn, "" without
};

// The gap table of runs scored per environment (score_runs with by = env). UsageError when no
// run has the environment reference (naming the environments there are), when a method has no
// run on it, when no run has another environment, or a method has two runs on one domain; with vs not a method of the
// runs, an OptionError (vs). Intervals with scored.opts.bootstrap > 0 resamples.
GapTable gap_table(const ScoredRuns& scored, TableMetric metric, const std::string& reference,
                   const std::string& vs = "");

// The CSV: method,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds, and with vs the
// columns vs,diff,diff_lo,diff_hi,diff_frames,diff_paired,diff_excludes_zero (empty for the vs
// method itself). Empty fields for values that are not finite.
std::string gap_csv(const GapTable& t);
// The report's <table class="gap" id="gap-METRIC">: a row per method, a column per domain.
std::string gap_html(const GapTable& t);

}  // namespace dgkit::metrics
