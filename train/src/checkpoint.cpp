// Checkpoint metadata, archives, and the torch-free queries of train.hpp on checkpoints.
#include "checkpoint.hpp"

#include <map>
#include <sstream>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"

namespace dgkit::train {

namespace fs = std::filesystem;

namespace detail {

nlohmann::json Meta::to_json() const {
  return {{"method", method},
          {"stage_index", stage_index},
          {"stage", stage},
          {"step", step},
          {"total_steps", total},
          {"n_envs", n_envs},
          {"envs", envs},
          {"options", options},
          {"dgkit_version", kVersion},
          {"dataset_manifest_sha256", manifest_sha256},
          {"provenance", provenance}};
}

Meta Meta::from_json(const nlohmann::json& j) {
  Meta m;
  m.method = j.at("method");
  m.stage_index = j.at("stage_index");
  m.stage = j.at("stage");
  m.step = j.at("step");
  m.total = j.at("total_steps");
  m.n_envs = j.at("n_envs");
  m.envs = j.at("envs").get<std::vector<std::string>>();
  m.options = j.at("options");
  m.manifest_sha256 = j.at("dataset_manifest_sha256");
  m.provenance = j.value("provenance", nlohmann::json::object());
  return m;
}

std::string save_bytes(const Meta& meta, torch::nn::Module& net, const std::vector<torch::optim::Optimizer*>& opts) {
  torch::serialize::OutputArchive a;
  a.write("meta", c10::IValue(meta.to_json().dump()));
  torch::serialize::OutputArchive n;
  net.save(n);
  a.write("net", n);
  for (std::size_t i = 0; i < opts.size(); ++i) {
    torch::serialize::OutputArchive o;
    opts[i]->save(o);
    a.write("opt" + std::to_string(i), o);
  }
  std::ostringstream out;
  a.save_to(out);
  return out.str();
}

torch::serialize::InputArchive open_archive(const fs::path& file) {
  if (!fs::exists(file)) throw DataError(file.string(), 0, "checkpoint not found");
  torch::serialize::InputArchive a;
  try {
    a.load_from(file.string());
  } catch (const c10::Error& e) {
    throw DataError(file.string(), 0, "not a dgtrain checkpoint (" + std::string(e.what_without_backtrace()) + ")");
  }
  return a;
}

Meta read_meta(torch::serialize::InputArchive& a, const fs::path& file) {
  c10::IValue v;
  if (!a.try_read("meta", v) || !v.isString())
    throw DataError(file.string(), 0, "not a dgtrain checkpoint (no metadata)");
  try {
    return Meta::from_json(nlohmann::json::parse(v.toStringRef()));
  } catch (const nlohmann::json::exception& e) {
    throw DataError(file.string(), 0, std::string("bad checkpoint metadata: ") + e.what());
  }
}

TrainOptions options_of(const Meta& m, const fs::path& file) {
  TrainOptions o;
  try {
    apply_json(o, m.options, file.string());
  } catch (const UsageError& e) {
    throw DataError(file.string(), 0, e.what());
  }
  return o;
}

torch::Device device_of(Device d) {
  if (d == Device::kCuda) {
    if (!torch::cuda::is_available())
      throw UsageError(
          "--device cuda: CUDA is not available (this LibTorch has no CUDA support or no GPU "
          "is visible); use --device cpu");
    return torch::Device(torch::kCUDA);
  }
  return torch::Device(torch::kCPU);
}

}  // namespace detail

std::string checkpoint_meta(const fs::path& ckpt) {
  auto a = detail::open_archive(ckpt);
  return detail::read_meta(a, ckpt).to_json().dump(2);
}

std::string parameters_digest(const fs::path& ckpt, const std::string& prefix) {
  auto a = detail::open_archive(ckpt);
  const detail::Meta meta = detail::read_meta(a, ckpt);
  detail::Net net(detail::options_of(meta, ckpt), meta.n_envs);
  torch::serialize::InputArchive na;
  a.read("net", na);
  net->load(na);
  std::map<std::string, torch::Tensor> all;
  for (const auto& p : net->named_parameters(true)) all[p.key()] = p.value();
  for (const auto& b : net->named_buffers(true)) all[b.key()] = b.value();
  std::string bytes;
  for (const auto& [name, t] : all) {
    if (name.rfind(prefix, 0) != 0) continue;
    const auto c = t.to(torch::kCPU).contiguous();
    bytes += name;
    bytes.append(static_cast<const char*>(c.data_ptr()), c.numel() * c.element_size());
  }
  return sha256_hex({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
}

}  // namespace dgkit::train
