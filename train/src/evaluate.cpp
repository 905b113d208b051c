// Eval-mode passes of the trainer: validation during training and the final model's figures.
#include <cstdio>

#include "trainer.hpp"

namespace dgkit::train::detail {

using torch::Tensor;

EvalFigures evaluate_model(Net& net, const TrainOptions& o, const DataSource& src, const torch::Device& dev,
                           Scored what) {
  const bool reference = what != Scored::kModel;
  const bool was_training = net->is_training();
  net->eval();
  EvalFigures f;
  double risk_num = 0, risk_den = 0, ade = 0;
  const std::size_t n = src.samples().size();
  for (std::size_t lo = 0; lo < n; lo += 64) {
    std::vector<std::size_t> ids;
    for (std::size_t i = lo; i < std::min(n, lo + 64); ++i) ids.push_back(i);
    Batch b = make_batch(src, ids, !reference);
    Tensors t = to_tensors(b, src.times(), dev, o);
    Tensor pred =
        reference ? torch::stack({t.v.unsqueeze(1) * t.t, torch::zeros_like(t.t)}, 2) : predict_batch(net, o, t);
    if (what == Scored::kConstantAcceleration) pred = pred + ca_offset(t.t, t.v, t.a);
    // With decoder_base "ca" the targets are relative to t.base; so must a reference be.
    if (reference && t.base.defined()) pred = pred - t.base;
    torch::NoGradGuard ng;
    // nn::risk is a mean over valid points: weight each batch by its point count.
    const double pts = t.mask.sum().item<double>();
    risk_num += nn::risk(pred, t.y, t.head, t.mask, o.alpha, o.dist_scale_m).item<double>() * pts;
    risk_den += pts;
    const auto err = (pred - t.y).norm(2, 2) * t.mask;
    ade += (err.sum(1) / t.mask.sum(1).clamp_min(1.0)).sum().item<double>();
  }
  f.samples = n;
  f.risk = risk_den > 0 ? risk_num / risk_den : 0.0;
  f.ade_m = n > 0 ? ade / double(n) : 0.0;
  if (was_training) net->train();
  return f;
}

// Stages that leave a model that predicts (not gan) are scored on the validation split.
void Trainer::validate(const Stage& st, std::int64_t step) {
  if (!val_ || val_->samples().empty() || st.info.kind == StepKind::kGan || comm_->rank() != 0) return;

  const EvalFigures f = evaluate_model(net_, o_, *val_, dev_);
  append_metrics({{"stage", st.name},
                  {"step", step},
                  {"total_step", total_},
                  {"val_risk", f.risk},
                  {"val_ade_m", f.ade_m},
                  {"val_samples", f.samples}});
  char line[128];
  std::snprintf(line, sizeof line, "%s: step %lld validation ADE %.3f m (%zu frames)", st.name.c_str(),
                static_cast<long long>(step), f.ade_m, f.samples);
  log(line);
}

// The trivial references x = v·t and constant acceleration on the validation frames, once at
// the start of a run.
void Trainer::log_validation_reference() {
  if (!val_ || val_->samples().empty() || comm_->rank() != 0) return;
  const EvalFigures cv = evaluate_model(net_, o_, *val_, dev_, Scored::kConstantVelocity);
  const EvalFigures ca = evaluate_model(net_, o_, *val_, dev_, Scored::kConstantAcceleration);
  for (const auto& [name, fig] : {std::pair{"x = v t", &cv}, std::pair{"ca", &ca}})
    append_metrics({{"stage", "validation"},
                    {"step", 0},
                    {"total_step", total_},
                    {"baseline", name},
                    {"val_risk", fig->risk},
                    {"val_ade_m", fig->ade_m},
                    {"val_samples", fig->samples}});
  char line[160];
  std::snprintf(line, sizeof line, "validation: %zu frames, x = v t scores ADE %.3f m, constant acceleration %.3f m",
                cv.samples, cv.ade_m, ca.ade_m);
  log(line);
}

void Trainer::final_evaluation(RunResult& res) {
  // Scored as predict() sees the frames: live crops at the frames' own poses, not jittered.
  std::shared_ptr<const DataSource> src = src_;
  if (src_->options().live_routemaps() && src_->options().live.jitter()) {
    SourceOptions so = src_->options();
    so.live.jitter_heading_rad = so.live.jitter_offset_m = 0.0;
    so.cache_images = false;
    src = std::make_shared<DataSource>(dss_, so);
  }
  const EvalFigures f = evaluate_model(net_, o_, *src, dev_);
  res.eval_risk = f.risk;
  res.eval_ade_m = f.ade_m;
  nlohmann::ordered_json j{{"stage", "eval"}, {"step", 0},        {"total_step", total_}, {"split", "train"},
                           {"risk", f.risk},  {"ade_m", f.ade_m}, {"samples", f.samples}};
  if (val_ && !val_->samples().empty()) {
    const EvalFigures v = evaluate_model(net_, o_, *val_, dev_);
    res.val_ade_m = v.ade_m;
    j["val_risk"] = v.risk;
    j["val_ade_m"] = v.ade_m;
    j["val_samples"] = v.samples;
  }
  append_metrics(j);
}

}  // namespace dgkit::train::detail
