#include "dgkit/sample/source.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::sample {

namespace {

constexpr std::size_t kCacheLimitBytes = std::size_t(2) << 30;


// Reads DATASET/routemaps/<set>/index.csv: sequence,index,image (relative to the dataset).
std::map<std::pair<std::string, std::int64_t>, std::filesystem::path> read_routemap_index(
    const std::filesystem::path& root, const std::filesystem::path& index) {
  std::map<std::pair<std::string, std::int64_t>, std::filesystem::path> out;
  const std::string text = read_file(index);
  std::istringstream in(text);
  std::string line;
  std::int64_t no = 0;
  int c_seq = -1, c_idx = -1, c_img = -1;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto f = text::split(line, ',');
    if (no == 1) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "sequence") c_seq = int(i);
        if (f[i] == "index") c_idx = int(i);
        if (f[i] == "image") c_img = int(i);
      }
      if (c_seq < 0 || c_idx < 0 || c_img < 0)
        throw DataError(index.string(), 1, "expected columns sequence,index,image");
      continue;
    }
    const int need = std::max({c_seq, c_idx, c_img}) + 1;
    if (int(f.size()) < need)
      throw DataError(index.string(), no, "expected " + std::to_string(need) + " fields, found " +
                                              std::to_string(f.size()));
    std::int64_t idx = 0;
    if (!text::parse_int64(f[c_idx], idx))
      throw DataError(index.string(), no, "column 'index': expected an integer, got '" +
                                              std::string(f[c_idx]) + "'");
    const std::string img(f[c_img]);
    if (!is_contained_relative_path(img))
      throw DataError(index.string(), no, "image path '" + img + "' leaves the dataset");
    out[{std::string(f[c_seq]), idx}] = root / img;
  }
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

constexpr int kFromBgr[3] = {2, 1, 0};  // imread's B, G, R -> R, G, B
constexpr int kFromRgb[3] = {0, 1, 2};

void decode_into(const std::filesystem::path& file, int w, int h, std::uint8_t* out) {
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw DataError(file.string(), 0, "cannot read the image");
  planes_into(m, w, h, kFromBgr, out);
}

}  // namespace

DataSource::DataSource(std::shared_ptr<const Dataset> ds, SourceOptions opts, bool all_frames, Split split)
    : ds_(std::move(ds)), opts_(std::move(opts)) {
  if (std::string e = opts_.future.check(); !e.empty()) throw UsageError(e);
  if (!(opts_.val_fraction >= 0 && opts_.val_fraction < 1))
    throw UsageError("val_fraction = " + std::to_string(opts_.val_fraction) + ": must be in [0, 1)");
  times_ = query_times(opts_.future);
  std::set<std::string> env_set;
  for (const auto& s : ds_->sequences) env_set.insert(s.info.env);
  envs_.assign(env_set.begin(), env_set.end());
  by_env_.resize(envs_.size());
  std::vector<std::string> turns;
  for (std::size_t si = 0; si < ds_->sequences.size(); ++si) {
    const auto& seq = ds_->sequences[si];
    const int env = int(std::find(envs_.begin(), envs_.end(), seq.info.env) - envs_.begin());
    const std::size_t n = seq.frames.size();
    const auto val_first = std::size_t(std::ceil(double(n) * (1.0 - opts_.val_fraction)));
    const double val_t = val_first < n ? double(seq.frames[val_first].t_ns) * 1e-9 : std::numeric_limits<double>::infinity();
    for (std::size_t fi = 0; fi < n; ++fi) {
      if (opts_.val_fraction > 0) {
        const bool in_val = fi >= val_first;
        if (split == Split::kValidation ? !in_val : (in_val || double(seq.frames[fi].t_ns) * 1e-9 + opts_.future.horizon_s >= val_t))
          continue;
      }
      const auto fut = future_of(seq, fi, times_, opts_.future.max_gap_s);
      if (!all_frames) {
        const bool full = std::all_of(fut.begin(), fut.end(), [](const FuturePoint& p) { return p.valid; });
        const bool any = std::any_of(fut.begin(), fut.end(), [](const FuturePoint& p) { return p.valid; });
        if (opts_.full_future_only ? !full : !any) continue;
      }
      by_env_[env].push_back(samples_.size());
      samples_.push_back({si, fi, env, samples_.size()});
      store_future(fut);
      turns.push_back(turn_class(fut, kTurnThresholdRad));
      max_speed_ = std::max(max_speed_, seq.frames[fi].speed);
    }
  }
  for (std::size_t e = 0; e < envs_.size(); ++e)
    if (by_env_[e].empty())
      warnings_.push_back("environment '" + envs_[e] + "' has no frame with a complete future");
  build_pools(turns);
  choose_routemaps();
  cached_bytes_ = live_ && opts_.live.jitter() ? image_bytes() / 2 : image_bytes();
  if (opts_.cache_images && samples_.size() * cached_bytes_ <= kCacheLimitBytes)
    cache_.resize(samples_.size());
}

DataSource::~DataSource() = default;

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

void DataSource::choose_routemaps() {
  const auto rm_root = ds_->root / "routemaps";
  std::vector<std::string> sets;
  std::error_code ec;
  if (std::filesystem::is_directory(rm_root, ec))
    for (const auto& d : std::filesystem::directory_iterator(rm_root))
      if (d.is_directory() && std::filesystem::exists(d.path() / "index.csv"))
        sets.push_back(d.path().filename().string());
  std::sort(sets.begin(), sets.end());
  if (opts_.live_routemaps()) {
    live_ = std::make_unique<LiveRoutemaps>(*ds_, opts_.live);
    routemap_set_ = kLiveRoutemaps;
    return;
  }
  std::string chosen = opts_.routemaps;
  const auto list = [&] {
    std::string s;
    for (const auto& n : sets) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? std::string("none") : s;
  };
  if (!chosen.empty() && std::find(sets.begin(), sets.end(), chosen) == sets.end())
    throw UsageError("--routemaps: no set '" + chosen + "' in " + rm_root.string() + " (found: " + list() + ")");
  if (chosen.empty() && sets.size() > 1)
    throw UsageError("--routemaps: the dataset has several route-map sets (" + list() + "); choose one");
  if (chosen.empty() && sets.size() == 1) chosen = sets[0];
  if (chosen.empty()) {
    warnings_.push_back("no route maps in " + rm_root.string() +
                        ": training on the camera image alone (route channels are zero)");
    return;
  }
  routemap_set_ = chosen;
  routemap_ = read_routemap_index(ds_->root, rm_root / chosen / "index.csv");
  std::size_t missing = 0;
  for (const auto& s : samples_)
    if (!routemap_.count({ds_->sequences[s.seq].info.name, ds_->sequences[s.seq].frames[s.frame].index}))
      ++missing;
  if (missing > 0)
    warnings_.push_back(std::to_string(missing) + " of " + std::to_string(samples_.size()) +
                        " frames have no crop in route-map set '" + chosen + "' (zero route channels)");
}

void DataSource::load_image(std::size_t i, float* out, std::uint64_t draw) const {
  thread_local std::vector<std::uint8_t> planes;
  planes.resize(image_bytes());
  load_planes(i, planes.data(), draw);
  // The float input is the 8-bit value / 255 (exactly: the same division for every reader).
  for (std::size_t k = 0; k < planes.size(); ++k) out[k] = planes[k] / 255.0f;
}

void DataSource::load_planes(std::size_t i, std::uint8_t* out, std::uint64_t draw) const {
  const std::size_t n = image_bytes(), half = n / 2;
  std::shared_ptr<const std::vector<std::uint8_t>> hit;
  if (!cache_.empty()) {
    std::lock_guard lock(cache_mutex_);
    hit = cache_.at(i);
  }
  if (hit) {
    std::copy(hit->begin(), hit->end(), out);
    if (cached_bytes_ < n) load_route(i, out + half, draw);
    return;
  }
  const auto& ref = samples_.at(i);
  const auto& seq = ds_->sequences[ref.seq];
  if (opts_.camera)
    decode_into(ds_->image_path(seq, seq.frames[ref.frame]), opts_.width, opts_.height, out);
  else
    std::fill(out, out + half, std::uint8_t(0));
  load_route(i, out + half, draw);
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
  const auto& seq = ds_->sequences[ref.seq];
  if (live_) {
    rasterize::CropImage crop;
    live_->render(ref.seq, ref.frame, draw, crop);
    planes_into(cv::Mat(crop.height, crop.width, CV_8UC3, crop.pixels.data()), opts_.width, opts_.height,
                kFromRgb, out);
    return;
  }
  const auto it = routemap_.find({seq.info.name, seq.frames[ref.frame].index});
  if (it != routemap_.end())
    decode_into(it->second, opts_.width, opts_.height, out);
  else
    std::fill(out, out + image_bytes() / 2, std::uint8_t(0));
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
  return float(ds_->sequences[ref.seq].frames[ref.frame].speed);
}

Batch make_batch(const DataSource& src, const std::vector<std::size_t>& samples, bool images, std::uint64_t draw) {
  Batch b;
  b.n = int(samples.size());
  b.k = int(src.times().size());
  b.channels = DataSource::kChannels;
  b.height = src.options().height;
  b.width = src.options().width;
  const std::size_t img = src.image_floats();
  if (images) b.images.resize(img * b.n);
  b.speed.resize(b.n);
  b.future.resize(std::size_t(b.n) * b.k * 2);
  b.heading.resize(std::size_t(b.n) * b.k);
  b.mask.resize(std::size_t(b.n) * b.k);
  b.env.resize(b.n);
  b.sample.resize(b.n);
  for (int j = 0; j < b.n; ++j) {
    const std::size_t s = samples[j];
    if (images) src.load_image(s, b.images.data() + img * j, mix64(draw ^ mix64(std::uint64_t(j))));
    src.load_future(s, b.future.data() + std::size_t(j) * b.k * 2, b.heading.data() + std::size_t(j) * b.k,
                    b.mask.data() + std::size_t(j) * b.k);
    b.speed[j] = src.speed(s);
    b.env[j] = src.samples()[s].env;
    b.sample[j] = std::int64_t(s);
  }
  return b;
}

void mirror_sample(Batch& b, int j) {
  const std::size_t k = std::size_t(b.k);
  for (std::size_t i = 0; i < k; ++i) {
    b.future[(std::size_t(j) * k + i) * 2 + 1] *= -1.0f;
    b.heading[std::size_t(j) * k + i] *= -1.0f;
  }
  if (b.images.empty()) return;
  const std::size_t w = std::size_t(b.width), h = std::size_t(b.height), plane = w * h;
  float* img = b.images.data() + std::size_t(j) * std::size_t(b.channels) * plane;
  for (int c = 0; c < b.channels; ++c) {
    float* p = img + std::size_t(c) * plane;
    if (c < 3) {  // camera: columns reversed
      for (std::size_t y = 0; y < h; ++y) std::reverse(p + y * w, p + (y + 1) * w);
    } else {      // route map: rows reversed
      for (std::size_t y = 0; y < h / 2; ++y) std::swap_ranges(p + y * w, p + (y + 1) * w, p + (h - 1 - y) * w);
    }
  }
}

}  // namespace dgkit::sample
