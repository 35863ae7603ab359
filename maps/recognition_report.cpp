#include "maps/recognition_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.h"
#include "maps/svg_plot.h"

namespace facet::maps {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const char* lightingOf(const std::string& s) { return s == "lighting" || s == "both" ? "+" : s == "unknown" ? "" : "-"; }
const char* dynamicOf(const std::string& s) { return s == "dynamic" || s == "both" ? "+" : s == "unknown" ? "" : "-"; }

}  // namespace

std::string datasetSlug(const eval::RecognitionDataset& d) { return d.name.rfind("7-Scenes", 0) == 0 ? "7scenes" : "synthetic"; }

std::string recognitionTable(const eval::RecognitionDataset& d, double th) {
  std::ostringstream s;
  const bool synthetic = datasetSlug(d) == "synthetic";
  s << "## " << d.name << " (" << d.map_models << " local models from " << d.map_frames << " map images; "
    << d.queries.size() << " queries; recognition.min_score = " << th << ")\n\n";
  if (synthetic) s << "| subset | lighting change | dynamic objects | total | correct | % | FCHI median | FCHI = 1 | hypotheses / query | processing ms | localisation ms |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  else s << "| subset | total | correct | % | FCHI median | FCHI = 1 | hypotheses / query | processing ms | localisation ms |\n|---|---|---|---|---|---|---|---|---|\n";
  size_t all_n = 0, all_c = 0;
  for (const std::string& sub : d.subsets) {
    std::vector<double> fchi, hyp, proc, loc;
    size_t n = 0, c = 0, first = 0, with_fchi_total = 0;
    for (const auto& q : d.queries) {
      if (q.subset != sub) continue;
      ++n;
      c += q.correctAt(th);
      if (q.positive) {
        ++with_fchi_total;
        fchi.push_back(q.fchi > 0 ? q.fchi : 1e9);
        first += q.fchi == 1;
      }
      hyp.push_back(q.generated);
      proc.push_back(q.processing.total());
      loc.push_back(q.localisation.total_ms);
    }
    all_n += n, all_c += c;
    const double fm = median(fchi);
    const std::string fchi_s = with_fchi_total == 0 ? "–" : fm >= 1e9 ? "none" : fmt("%.0f", fm);
    const std::string first_s = with_fchi_total == 0 ? "–" : fmt("%.0f %%", 100.0 * first / with_fchi_total);
    s << "| " << sub << " | ";
    if (synthetic) s << lightingOf(sub) << " | " << dynamicOf(sub) << " | ";
    s << n << " | " << c << " | " << fmt("%.1f", n ? 100.0 * c / n : 0) << " | " << fchi_s << " | " << first_s
      << " | " << fmt("%.0f", median(hyp)) << " | " << fmt("%.1f", median(proc)) << " | "
      << fmt("%.1f", median(loc)) << " |\n";
  }
  s << "| Σ | ";
  if (synthetic) s << " | | ";
  s << all_n << " | " << all_c << " | " << fmt("%.1f", all_n ? 100.0 * all_c / all_n : 0) << " | | | | | |\n\n";
  // Why positives failed, from truth_score (the right local model's score at
  // the true pose): the debugger's first question.
  bool any_failure = false;
  std::ostringstream f;
  f << "Positive queries not correct at the operating threshold, by cause (truth = the nearest right local model's "
       "score at the ground-truth pose, `truth_score` in the CSV):\n\n"
    << "| subset | failures | right pose, not accepted | never generated (truth scores higher) | outscored (a wrong "
       "pose scores higher than the truth) |\n|---|---|---|---|---|\n";
  for (const std::string& sub : d.subsets) {
    size_t n = 0, right = 0, missed = 0, outscored = 0;
    for (const auto& q : d.queries) {
      if (q.subset != sub || !q.positive || q.correctAt(th)) continue;
      ++n;
      if (q.pose_ok) ++right;
      else if (!std::isnan(q.truth_score) && q.truth_score > q.score) ++missed;
      else ++outscored;
    }
    if (n == 0) continue;
    any_failure = true;
    f << "| " << sub << " | " << n << " | " << right << " | " << missed << " | " << outscored << " |\n";
  }
  if (any_failure) s << f.str() << "\n";
  // Stage times.
  std::vector<double> bp, pl, li, de, ge, ev, re;
  for (const auto& q : d.queries) {
    bp.push_back(q.processing.back_projection_ms), pl.push_back(q.processing.planes_ms);
    li.push_back(q.processing.lines_ms), de.push_back(q.processing.descriptors_ms);
    ge.push_back(q.localisation.generation_ms), ev.push_back(q.localisation.evaluation_ms);
    re.push_back(q.localisation.refinement_ms);
  }
  s << "Median ms per query (wall time, " << "the evaluation's threads share the machine; "
    << "the single-thread figures are the benchmark's): back-projection " << fmt("%.2f", median(bp)) << ", planes "
    << fmt("%.2f", median(pl)) << ", lines " << fmt("%.2f", median(li)) << ", descriptors "
    << fmt("%.2f", median(de)) << "; generation " << fmt("%.2f", median(ge)) << ", evaluation "
    << fmt("%.2f", median(ev)) << ", refinement " << fmt("%.2f", median(re)) << ". Map built in "
    << fmt("%.1f", d.map_build_s) << " s.\n\n";
  const auto& b = d.balanced;
  s << "Balanced operating point: min_score = " << fmt("%.1f", b.min_score) << " gives "
    << fmt("%.1f", 100 * b.positives_correct) << " % of positives correct and " << fmt("%.1f", 100 * b.unknowns_rejected)
    << " % of unknown places rejected.\n\n";
  // Trade-off table: a handful of thresholds.
  s << "| min_score | positives correct % | unknowns rejected % |\n|---|---|---|\n";
  std::vector<double> ths = {0, 10, 20, 30, 40, 50, 60, 80, 100, 150};
  ths.push_back(th);
  ths.push_back(b.min_score);
  std::sort(ths.begin(), ths.end());
  ths.erase(std::unique(ths.begin(), ths.end()), ths.end());
  size_t npos = 0, nunk = 0;
  for (const auto& q : d.queries) (q.positive ? npos : nunk)++;
  for (double t : ths) {
    size_t pc = 0, ur = 0;
    for (const auto& q : d.queries)
      if (q.correctAt(t)) (q.positive ? pc : ur)++;
    s << "| " << fmt("%.1f", t) << (t == th ? " (operating)" : "") << " | "
      << fmt("%.1f", npos ? 100.0 * pc / npos : 0) << " | " << fmt("%.1f", nunk ? 100.0 * ur / nunk : 100) << " |\n";
  }
  s << "\n";
  return s.str();
}

std::vector<std::filesystem::path> writeRecognitionFiles(const eval::RecognitionDataset& d, double th,
                                                         const std::filesystem::path& out) {
  std::vector<std::filesystem::path> files;
  const std::string slug = datasetSlug(d);
  std::ostringstream q;
  q << "subset,query,positive,answer,in_place,score,posterior,accepted,model_ok,pose_ok,correct,t_err_m,r_err_deg,"
       "fchi,hypotheses,processing_ms,localisation_ms,truth_score\n";
  for (const auto& x : d.queries)
    q << x.subset << ',' << x.name << ',' << x.positive << ',' << x.answer << ',' << x.in_place << ','
      << fmt("%.3f", x.score) << ',' << fmt("%.4f", x.posterior) << ',' << x.acceptedAt(th) << ',' << x.model_ok
      << ',' << x.pose_ok << ',' << x.correctAt(th) << ',' << fmt("%.4f", x.t_err_m) << ','
      << fmt("%.3f", x.r_err_deg) << ',' << x.fchi << ',' << x.generated << ','
      << fmt("%.3f", x.processing.total()) << ',' << fmt("%.3f", x.localisation.total_ms) << ','
      << (std::isnan(x.truth_score) ? std::string() : fmt("%.3f", x.truth_score)) << '\n';
  files.push_back(out / (slug + "_queries.csv"));
  writeFileAtomically(files.back(), q.str());
  std::ostringstream t;
  t << "min_score,positives_correct,unknowns_rejected\n";
  for (const auto& p : d.tradeoff)
    t << fmt("%.4f", p.min_score) << ',' << fmt("%.4f", p.positives_correct) << ',' << fmt("%.4f", p.unknowns_rejected)
      << '\n';
  files.push_back(out / (slug + "_tradeoff.csv"));
  writeFileAtomically(files.back(), t.str());
  LinePlot plot;
  plot.title = d.name + ": positives correct vs unknown places rejected";
  plot.x_label = "unknown-place queries rejected (%)";
  plot.y_label = "positive queries correctly recognised (%)";
  plot.x_min = 0, plot.x_max = 100, plot.y_min = 0, plot.y_max = 100;
  PlotSeries s;
  s.name = "Facet (recognition.min_score sweeps)";
  // In threshold order: rejections rise as correct positives fall.
  for (const auto& p : d.tradeoff) s.points.push_back({100 * p.unknowns_rejected, 100 * p.positives_correct});
  plot.series.push_back(s);
  size_t npos = 0, nunk = 0, pc = 0, ur = 0;
  for (const auto& x : d.queries) {
    (x.positive ? npos : nunk)++;
    if (x.correctAt(th)) (x.positive ? pc : ur)++;
  }
  plot.markers.push_back({nunk ? 100.0 * ur / nunk : 100, npos ? 100.0 * pc / npos : 0,
                          "min_score " + fmt("%.0f", th)});
  if (slug == "7scenes") {
    // Peers measured on this machine on the same protocol (issue [5/7]).
    plot.markers.push_back({84.8, 89.6, "DLoopDetector"});
    plot.markers.push_back({90.9, 83.6, "ORB+PnP"});
    plot.markers.push_back({90.9, 47.8, "DBoW2"});
    plot.h_lines.push_back({92, "bar: 92 % of positives"});
  }
  // Zoom to where the curve and the markers are (whole tens).
  double lo_x = 100, lo_y = 100;
  for (const auto& p : plot.series[0].points)
    if (p.second > 0) lo_x = std::min(lo_x, p.first), lo_y = std::min(lo_y, p.second);
  for (const auto& m : plot.markers) lo_x = std::min(lo_x, m.x), lo_y = std::min(lo_y, m.y);
  plot.x_min = std::max(0.0, std::floor(lo_x / 10 - 0.5) * 10);
  plot.y_min = std::max(0.0, std::floor(lo_y / 10 - 0.5) * 10);
  files.push_back(out / (slug + "_tradeoff.svg"));
  writeSvg(files.back(), plot);
  return files;
}

}  // namespace facet::maps
