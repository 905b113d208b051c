// dgtrain predict: a finished model's trajectories for every frame of a dataset.
#include "checkpoint.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"

namespace dgkit::train {

std::vector<PredictedTrajectory> predict(const PredictOptions& po,
                                         const std::function<void(const std::string&)>& warn) {
  auto a = detail::open_archive(po.model);
  const detail::Meta meta = detail::read_meta(a, po.model);
  if (meta.stage != "done")
    throw UsageError("--model " + po.model.string() + ": training has not finished (stage " + meta.stage +
                     "); use the run's model.pt");
  const TrainOptions o = detail::options_of(meta, po.model);
  const auto dev = detail::device_of(po.device);
  set_threads(po.threads);
  detail::Net net(o, meta.n_envs);
  torch::serialize::InputArchive na;
  a.read("net", na);
  net->load(na);
  net->to(dev);
  net->eval();

  const auto ds = detail::open_dataset(po.dataset, po.poses, o.uses_camera());
  SourceOptions so = detail::source_options_of(o);
  so.cache_images = false;
  so.turn_balance = false;  // every frame, once
  so.val_fraction = 0.0;
  so.live.jitter_heading_rad = so.live.jitter_offset_m = 0.0;  // live crops at the frames' poses
  if (so.live_routemaps()) {
    if (!po.map_cache.empty()) so.live.cache = po.map_cache;
    if (!po.map.empty()) {
      so.live.map = po.map;
      so.maps.clear();
    } else if (o.map.size() > 1) {
      throw UsageError("--map: the model was trained on " + std::to_string(o.map.size()) +
                       " datasets with a map each; give the map of " + po.dataset.string());
    }
  } else if (!po.map_cache.empty()) {
    throw UsageError("--map-cache " + po.map_cache + ": the model draws no route maps from a map (routemaps '" +
                     o.routemaps + "', inputs " + name_of(o.inputs) + ")");
  } else if (!po.map.empty() && !so.route) {
    throw UsageError("--map " + po.map.string() + ": the model reads no route map (inputs " + name_of(o.inputs) + ")");
  } else if (!po.map.empty()) {
    throw UsageError("--map " + po.map.string() + ": the model reads route-map crops from files (set '" + o.routemaps +
                     "'), not from a map");
  }
  DataSource src(ds, so, /*all_frames=*/true);
  if (warn)
    for (const auto& w : src.warnings()) warn(w);

  std::vector<PredictedTrajectory> out;
  const auto& samples = src.samples();
  for (std::size_t lo = 0; lo < samples.size(); lo += std::size_t(po.batch)) {
    std::vector<std::size_t> ids;
    for (std::size_t i = lo; i < std::min(samples.size(), lo + po.batch); ++i) ids.push_back(i);
    Batch b = make_batch(src, ids, true);
    detail::Tensors t = detail::to_tensors(b, src.times(), dev, o);
    auto pred = detail::predict_batch(net, o, t);
    if (t.base.defined()) pred = pred + t.base;  // decoder_base "ca": back to the ego frame
    pred = pred.to(torch::kCPU).contiguous();
    const auto* p = pred.data_ptr<float>();
    for (int j = 0; j < t.n; ++j) {
      const auto& ref = samples[ids[j]];
      const auto& seq = src.sequence(ref);
      PredictedTrajectory tr;
      tr.sequence = seq.info.name;
      tr.index = seq.frames[ref.frame].index;
      for (int k = 0; k < b.k; ++k) {
        tr.t.push_back(src.times()[k]);
        tr.x.push_back(p[(j * b.k + k) * 2]);
        tr.y.push_back(p[(j * b.k + k) * 2 + 1]);
      }
      out.push_back(std::move(tr));
    }
  }
  return out;
}

}  // namespace dgkit::train
