#include "dgkit/sample/source.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/rasterize/crop_set.hpp"
#include "dgkit/sample/image.hpp"

namespace dgkit::sample {

namespace {

constexpr std::size_t kCacheLimitBytes = std::size_t(2) << 30;

// Reads DATASET/routemaps/<set>/index.csv: sequence,index,image (relative to the dataset).
std::map<std::pair<std::string, std::int64_t>, std::filesystem::path> read_routemap_index(
    const std::filesystem::path& root, const std::filesystem::path& index) {
  std::map<std::pair<std::string, std::int64_t>, std::filesystem::path> out;
  for (auto& r : rasterize::read_crop_index(index)) out[{std::move(r.sequence), r.index}] = root / r.image;
  return out;
}

// Resizes an 8-bit 3-channel image to w×h (INTER_AREA) and writes its planes in the order
// `order` (indices of m's channels): three 8-bit planes of w×h.
void planes_into(cv::Mat m, int w, int h, const int (&order)[3], std::uint8_t* out) {
  if (m.cols != w || m.rows != h) {
    cv::Mat r;
    cv::resize(m, r, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    m = r;
  }
  const std::size_t plane = std::size_t(w) * h;
  for (int y = 0; y < h; ++y) {
    const auto* row = m.ptr<cv::Vec3b>(y);
    std::uint8_t* p0 = out + std::size_t(y) * w;
    for (int x = 0; x < w; ++x) {
      p0[x] = row[x][order[0]];
      p0[plane + x] = row[x][order[1]];
      p0[2 * plane + x] = row[x][order[2]];
    }
  }
}

constexpr int kFromRgb[3] = {0, 1, 2};

// read_rgb's pixels are cv::imread's (image.hpp), and INTER_AREA treats each channel alike, so
// the planes are those of imread + resize, bit for bit.
void decode_into(const std::filesystem::path& file, int w, int h, std::uint8_t* out) {
  thread_local RgbImage img;
  read_rgb(file, img);
  planes_into(cv::Mat(img.height, img.width, CV_8UC3, img.pixels.data()), w, h, kFromRgb, out);
}

}  // namespace

DataSource::DataSource(std::shared_ptr<const Dataset> ds, SourceOptions opts, bool all_frames, Split split)
    : DataSource(std::vector<std::shared_ptr<const Dataset>>{std::move(ds)}, std::move(opts), all_frames, split) {}

DataSource::DataSource(std::vector<std::shared_ptr<const Dataset>> datasets, SourceOptions opts, bool all_frames,
                       Split split)
    : opts_(std::move(opts)) {
  if (datasets.empty()) throw UsageError("no dataset given");
  throw_if_invalid(opts_.future.check());
  if (!(opts_.val_fraction >= 0 && opts_.val_fraction < 1))
    throw UsageError("val_fraction = " + std::to_string(opts_.val_fraction) + ": must be in [0, 1)");
  if (std::string e = accel_window_rule(opts_.accel_window_s); !e.empty())
    throw UsageError("accel_window_s = " + std::to_string(opts_.accel_window_s) + ": " + e);
  if (opts_.history_points != 0) throw_if_invalid(history_rule(opts_.history_s, opts_.history_points));
  if (opts_.live_routemaps() && opts_.maps.size() > 1 && opts_.maps.size() != datasets.size())
    throw UsageError("maps: " + std::to_string(opts_.maps.size()) + " maps for " + std::to_string(datasets.size()) +
                     " datasets: give one map for all or one per dataset, in the same order");
  for (auto& d : datasets) {
    if (!d) throw UsageError("no dataset given");
    parts_.emplace_back();
    parts_.back().ds = std::move(d);
  }
  times_ = query_times(opts_.future);
  label_envs();
  std::vector<std::string> turns;
  collect_samples(all_frames, split, turns);
  for (std::size_t e = 0; e < envs_.size(); ++e)
    if (by_env_[e].empty()) warnings_.push_back("environment '" + envs_[e] + "' has no frame with a complete future");
  build_pools(turns);
  std::vector<std::string> sets;
  for (std::size_t p = 0; p < parts_.size() && opts_.route; ++p) {
    choose_routemaps(parts_[p], p);
    if (std::find(sets.begin(), sets.end(), parts_[p].routemap_set) == sets.end())
      sets.push_back(parts_[p].routemap_set);
  }
  for (const auto& n : sets)
    if (!n.empty()) routemap_set_ += (routemap_set_.empty() ? "" : ", ") + n;
  const bool jittered = opts_.live_routemaps() && opts_.live.jitter();
  cached_bytes_ = jittered ? image_bytes() / 2 : image_bytes();
  if (opts_.cache_images && cached_bytes_ > 0 && samples_.size() * cached_bytes_ <= kCacheLimitBytes)
    cache_.resize(samples_.size());
}

// Environment labels: each sequence's own; one found in several datasets becomes
// "<folder>/<env>" in each (folder: the dataset folder's name, or "dataset<i>" when two
// datasets share a folder name). Sorted, as with one dataset.
void DataSource::label_envs() {
  std::map<std::string, std::set<std::size_t>> parts_of;
  for (std::size_t p = 0; p < parts_.size(); ++p)
    for (const auto& s : parts_[p].ds->sequences) parts_of[s.info.env].insert(p);
  std::vector<std::string> folder(parts_.size());
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    folder[p] = std::filesystem::absolute(parts_[p].ds->root).lexically_normal().filename().string();
    if (folder[p].empty()) folder[p] = std::filesystem::absolute(parts_[p].ds->root).parent_path().filename().string();
  }
  std::vector<std::string> qualifier = folder;
  for (std::size_t p = 0; p < parts_.size(); ++p)
    if (std::count(folder.begin(), folder.end(), folder[p]) > 1) qualifier[p] = "dataset" + std::to_string(p + 1);
  const auto label = [&](std::size_t p, const std::string& env) {
    return parts_of[env].size() > 1 ? qualifier[p] + "/" + env : env;
  };
  std::set<std::string> env_set;
  for (std::size_t p = 0; p < parts_.size(); ++p)
    for (const auto& s : parts_[p].ds->sequences) env_set.insert(label(p, s.info.env));
  envs_.assign(env_set.begin(), env_set.end());
  by_env_.resize(envs_.size());
  for (std::size_t p = 0; p < parts_.size(); ++p)
    for (const auto& s : parts_[p].ds->sequences)
      parts_[p].seq_env.push_back(int(std::find(envs_.begin(), envs_.end(), label(p, s.info.env)) - envs_.begin()));
}

void DataSource::collect_samples(bool all_frames, Split split, std::vector<std::string>& turns) {
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    const Dataset& ds = *parts_[p].ds;
    for (std::size_t si = 0; si < ds.sequences.size(); ++si) {
      const auto& seq = ds.sequences[si];
      const int env = parts_[p].seq_env[si];
      const std::size_t n = seq.frames.size();
      const auto val_first = std::size_t(std::ceil(double(n) * (1.0 - opts_.val_fraction)));
      const double val_t =
          val_first < n ? double(seq.frames[val_first].t_ns) * 1e-9 : std::numeric_limits<double>::infinity();
      for (std::size_t fi = 0; fi < n; ++fi) {
        if (opts_.val_fraction > 0) {
          const bool in_val = fi >= val_first;
          if (split == Split::kValidation
                  ? !in_val
                  : (in_val || double(seq.frames[fi].t_ns) * 1e-9 + opts_.future.horizon_s >= val_t))
            continue;
        }
        const auto fut = future_of(seq, fi, times_, opts_.future.max_gap_s);
        if (!all_frames) {
          const bool full = std::all_of(fut.begin(), fut.end(), [](const FuturePoint& q) { return q.valid; });
          const bool any = std::any_of(fut.begin(), fut.end(), [](const FuturePoint& q) { return q.valid; });
          if (opts_.full_future_only ? !full : !any) continue;
        }
        by_env_[env].push_back(samples_.size());
        samples_.push_back({p, si, fi, env, samples_.size()});
        store_future(fut);
        accel_.push_back(float(past_acceleration(seq, fi, opts_.accel_window_s, opts_.future.max_gap_s)));
        store_history(seq, fi);
        turns.push_back(turn_class(fut, kTurnThresholdRad));
        max_speed_ = std::max(max_speed_, seq.frames[fi].speed);
      }
    }
  }
}

DataSource::~DataSource() = default;

void DataSource::store_history(const Sequence& seq, std::size_t frame) {
  const int p = opts_.history_points;
  if (p <= 0) return;
  const std::size_t base = history_.size();
  history_.resize(base + 2 * std::size_t(p));
  past_motion(seq, frame, opts_.history_s, p, opts_.future.max_gap_s, history_.data() + base,
              history_.data() + base + p);
}

const float* DataSource::history(std::size_t i) const {
  const std::size_t row = 2 * std::size_t(std::max(opts_.history_points, 0));
  if (row == 0 || (i + 1) * row > history_.size())
    throw std::out_of_range("DataSource::history: sample " + std::to_string(i) + " of " +
                            std::to_string(samples_.size()) + " (history_points " +
                            std::to_string(opts_.history_points) + ")");
  return history_.data() + i * row;
}

// Row layout per sample: x, y interleaved [2K], heading [K], mask [K]; 0 where invalid.
void DataSource::store_future(const std::vector<FuturePoint>& fut) {
  const std::size_t k = fut.size(), base = futures_.size();
  futures_.resize(base + 4 * k, 0.0f);
  float* f = futures_.data() + base;
  for (std::size_t j = 0; j < k; ++j) {
    if (!fut[j].valid) continue;
    f[2 * j] = float(fut[j].x);
    f[2 * j + 1] = float(fut[j].y);
    f[2 * k + j] = float(fut[j].yaw);
    f[3 * k + j] = 1.0f;
  }
}

void DataSource::build_pools(const std::vector<std::string>& turn_of_sample) {
  for (const auto& t : turn_of_sample) ++turn_counts_[t];
  pools_ = by_env_;
  if (!opts_.turn_balance) return;
  for (auto& pool : pools_) {
    std::map<std::string, std::vector<std::size_t>> cls;
    for (std::size_t s : pool) cls[turn_of_sample[s]].push_back(s);
    const std::size_t straight = cls["straight"].size();
    for (const char* side : {"left", "right"}) {
      const auto& turn = cls[side];
      // Repeat the turns until they are as many as the straight samples (at least once each).
      for (std::size_t k = turn.size(); !turn.empty() && k < straight; ++k) pool.push_back(turn[k % turn.size()]);
    }
  }
}

void DataSource::choose_routemaps(Part& part, std::size_t index) {
  const Dataset& ds = *part.ds;
  const auto rm_root = ds.root / "routemaps";
  if (opts_.live_routemaps()) {
    LiveOptions lo = opts_.live;
    if (!opts_.maps.empty()) lo.map = opts_.maps.size() == 1 ? opts_.maps[0] : opts_.maps[index];
    part.live = std::make_unique<LiveRoutemaps>(ds, lo);
    warnings_.insert(warnings_.end(), part.live->warnings().begin(), part.live->warnings().end());
    part.routemap_set = kLiveRoutemaps;
    return;
  }
  std::vector<std::string> sets;
  std::error_code ec;
  if (std::filesystem::is_directory(rm_root, ec))
    for (const auto& d : std::filesystem::directory_iterator(rm_root))
      if (d.is_directory() && std::filesystem::exists(d.path() / "index.csv"))
        sets.push_back(d.path().filename().string());
  std::sort(sets.begin(), sets.end());
  std::string chosen = opts_.routemaps;
  const auto list = [&] {
    std::string s;
    for (const auto& n : sets) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? std::string("none") : s;
  };
  if (!chosen.empty() && std::find(sets.begin(), sets.end(), chosen) == sets.end())
    throw OptionError("routemaps", "'" + chosen + "'",
                      "no such set in " + rm_root.string() + " (found: " + list() + ")");
  if (chosen.empty() && sets.size() > 1)
    throw OptionError("routemaps", "''", ds.root.string() + " has several route-map sets (" + list() + "); choose one");
  if (chosen.empty() && sets.size() == 1) chosen = sets[0];
  if (chosen.empty()) {
    warnings_.push_back("no route maps in " + rm_root.string() +
                        ": training on the camera image alone (route channels are zero)");
    return;
  }
  part.routemap_set = chosen;
  part.routemap = read_routemap_index(ds.root, rm_root / chosen / "index.csv");
  index_packs(part);
  std::size_t missing = 0, of = 0;
  for (const auto& s : samples_) {
    if (s.part != index) continue;
    ++of;
    if (!part.routemap.count({ds.sequences[s.seq].info.name, ds.sequences[s.seq].frames[s.frame].index})) ++missing;
  }
  if (missing > 0)
    warnings_.push_back(std::to_string(missing) + " of " + std::to_string(of) + " frames of " + ds.root.string() +
                        " have no crop in route-map set '" + chosen + "' (zero route channels)");
}

void DataSource::index_packs(Part& part) {
  for (const auto& [key, file] : part.routemap) {
    if (file.extension() != rasterize::kPackExtension) continue;
    auto it = part.packs.find(file);
    if (it == part.packs.end())
      it = part.packs.emplace(file, std::make_shared<const rasterize::PackIndex>(rasterize::read_pack_index(file)))
               .first;
    const auto r = rasterize::find_record(*it->second, key.second);
    if (!r)
      throw DataError(file.string(), 0,
                      "frame " + std::to_string(key.second) + " of sequence " + key.first +
                          " is listed in index.csv but not in this pack");
    part.packed[key] = {it->second.get(), *r};
  }
}

void DataSource::load_image(std::size_t i, float* out, std::uint64_t draw) const {
  thread_local std::vector<std::uint8_t> planes;
  planes.resize(image_bytes());
  load_planes(i, planes.data(), draw);
  // The float input is the 8-bit value / 255 (exactly: the same division for every reader).
  for (std::size_t k = 0; k < planes.size(); ++k) out[k] = planes[k] / 255.0f;
}

void DataSource::load_planes(std::size_t i, std::uint8_t* out, std::uint64_t draw) const {
  const std::size_t n = image_bytes(), camera_bytes = 3 * std::size_t(opts_.width) * opts_.height;
  if (n == 0) return;
  std::shared_ptr<const std::vector<std::uint8_t>> hit;
  if (!cache_.empty()) {
    std::lock_guard lock(cache_mutex_);
    hit = cache_.at(i);
  }
  if (hit) {
    std::copy(hit->begin(), hit->end(), out);
    if (cached_bytes_ < n) load_route(i, out + camera_bytes, draw);
    return;
  }
  const auto& ref = samples_.at(i);
  const Dataset& ds = *parts_[ref.part].ds;
  const auto& seq = ds.sequences[ref.seq];
  if (opts_.camera && opts_.route) {  // the crop's bytes on their way while the camera image decodes
    const Part& part = parts_[ref.part];
    const auto key = std::make_pair(seq.info.name, seq.frames[ref.frame].index);
    if (const auto p = part.packed.find(key); p != part.packed.end()) {
      const auto& rec = p->second.first->records[p->second.second];
      read_ahead(p->second.first->file, rec.offset, rec.length);
    } else if (const auto it = part.routemap.find(key); it != part.routemap.end()) {
      read_ahead(it->second);
    }
  }
  if (opts_.camera)
    decode_into(ds.image_path(seq, seq.frames[ref.frame]), opts_.width, opts_.height, out);
  else
    std::fill(out, out + camera_bytes, std::uint8_t(0));
  if (opts_.route) load_route(i, out + camera_bytes, draw);
  if (!cache_.empty()) {
    auto copy = std::make_shared<const std::vector<std::uint8_t>>(out, out + cached_bytes_);
    std::lock_guard lock(cache_mutex_);
    cache_[i] = std::move(copy);
  }
}

void DataSource::preload(int threads) const {
  if (cache_.empty()) return;
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    std::vector<std::uint8_t> buf(image_bytes());
    try {
      for (std::size_t i = next++; i < samples_.size(); i = next++) load_planes(i, buf.data(), 0);
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      next = samples_.size();
    }
  };
  std::vector<std::thread> pool;
  const int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void DataSource::load_route(std::size_t i, std::uint8_t* out, std::uint64_t draw) const {
  const auto& ref = samples_.at(i);
  const Part& part = parts_[ref.part];
  const auto& seq = part.ds->sequences[ref.seq];
  if (part.live) {
    rasterize::CropImage crop;
    part.live->render(ref.seq, ref.frame, draw, crop);
    planes_into(cv::Mat(crop.height, crop.width, CV_8UC3, crop.pixels.data()), opts_.width, opts_.height, kFromRgb,
                out);
    return;
  }
  const auto key = std::make_pair(seq.info.name, seq.frames[ref.frame].index);
  if (const auto p = part.packed.find(key); p != part.packed.end()) {
    rasterize::CropImage crop = rasterize::read_pack_crop(*p->second.first, p->second.second);
    planes_into(cv::Mat(crop.height, crop.width, CV_8UC3, crop.pixels.data()), opts_.width, opts_.height, kFromRgb,
                out);
    return;
  }
  const auto it = part.routemap.find(key);
  if (it != part.routemap.end())
    decode_into(it->second, opts_.width, opts_.height, out);
  else
    std::fill(out, out + 3 * std::size_t(opts_.width) * opts_.height, std::uint8_t(0));
}

void DataSource::load_future(std::size_t i, float* xy, float* heading, float* mask) const {
  const std::size_t k = times_.size();
  const float* f = futures_.data() + samples_.at(i).ordinal * 4 * k;
  std::copy(f, f + 2 * k, xy);
  std::copy(f + 2 * k, f + 3 * k, heading);
  std::copy(f + 3 * k, f + 4 * k, mask);
}

float DataSource::speed(std::size_t i) const {
  const auto& ref = samples_.at(i);
  return float(sequence(ref).frames[ref.frame].speed);
}

}  // namespace dgkit::sample
