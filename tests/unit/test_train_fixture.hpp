#pragma once
// A tiny two-environment dataset with real PNG images for the dgtrain tests.
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/dataset.hpp"
#include "dgkit/train/options.hpp"
#include "synthetic.hpp"

namespace dgkit::test {

// A dataset of the given sequences with 32x16 images whose colour depends on the frame index
// and the environment (not on the speed); with_routemaps adds DATASET/routemaps/osm/ crops.
inline std::filesystem::path train_dataset_of(const std::string& tag, std::vector<Sequence> seqs,
                                              bool with_routemaps = false) {
  const auto root = temp_dir(tag);
  DatasetWriter w(root);
  std::string index = "sequence,index,image\n";
  for (const auto& s : seqs)
    for (const auto& f : s.frames) {
      cv::Mat img(16, 32, CV_8UC3, cv::Scalar(double(f.index * 5 % 255), s.info.env == "rain" ? 200.0 : 30.0, 90.0));
      cv::circle(img, {int(f.index % 32), 8}, 3, cv::Scalar(255, 255, 255), -1);
      std::vector<std::uint8_t> png;
      cv::imencode(".png", img, png);
      w.put_file(f.image, png);
      if (with_routemaps) {
        const std::string rel = "routemaps/osm/" + s.info.name + "_" + std::to_string(f.index) + ".png";
        cv::Mat rm(16, 32, CV_8UC3, cv::Scalar(0, 0, 0));
        cv::line(rm, {16, 16}, {16 + int(f.index % 8), 0}, cv::Scalar(255, 0, 0), 2);
        std::filesystem::create_directories((root / rel).parent_path());
        cv::imwrite((root / rel).string(), rm);
        index += s.info.name + "," + std::to_string(f.index) + "," + rel + "\n";
      }
    }
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = {49.0, 8.4, 100.0};
  m.image_width = 32;
  m.image_height = 16;
  for (const auto& s : seqs) m.sequences.push_back(s.info);
  w.commit(m, seqs);
  if (with_routemaps) {
    std::ofstream(root / "routemaps/osm/index.csv") << index;
    std::ofstream(root / "routemaps/osm/routemaps.json") << "{}\n";
  }
  return root;
}

// Two sequences (envs "sunny" and "rain") of n frames at 10 Hz.
inline std::filesystem::path tiny_train_dataset(const std::string& tag, int n = 50, bool with_routemaps = false) {
  return train_dataset_of(
      tag,
      {make_sequence("a", "sunny", n, 0.1, straight(5.0, 0.3)), make_sequence("b", "rain", n, 0.1, circle(3.0, 20.0))},
      with_routemaps);
}

// Small, fast options for tests.
inline train::TrainOptions tiny_options(const std::string& method) {
  train::TrainOptions o;
  o.method = method;
  o.image_width = 32;
  o.image_height = 16;
  o.encoder_channels = {4, 8};
  o.encoder_kernels = {3, 3};
  o.encoder_strides = {1, 1};
  o.encoder_fc = 16;
  o.latent_dim = 8;
  o.decoder_width = 32;
  o.critic_width = 16;
  o.batch = 4;
  o.steps = 3;
  o.gan_steps = 3;
  o.pretrain_steps = 2;
  o.n_critic = 2;
  o.latent_steps = 3;
  o.latent_batch = 16;
  o.rip_k = 2;
  o.rip_steps = 3;
  o.threads = 1;
  o.loader_threads = 2;
  o.checkpoint_every = 2;
  return o;
}

}  // namespace dgkit::test
