#pragma once
// The one list of TrainOptions' fields, in declaration order (private to dgkit::train_options):
// JSON serialisation and parsing (options.cpp) and the numeric rules (options_check.cpp) are
// generated from it.
// clang-format off
#define DGKIT_TRAIN_FIELDS(X) \
  X(method) X(preset) X(image_width) X(image_height) X(routemaps) X(map) X(route) X(strict_map) X(map_cache) X(crop_width) \
  X(crop_height) X(crop_resolution) X(jitter_heading_deg) X(jitter_offset_m) X(poses) \
  X(future_points) X(horizon_s) X(max_gap_s) X(loader_threads) X(cache_images) X(inputs) \
  X(kinematics) X(accel_window_s) X(accel_scale_mps2) X(history_s) X(history_points) X(turn_balance) X(mirror) X(val_fraction) \
  X(val_every) X(encoder_channels) X(encoder_kernels) X(encoder_strides) X(encoder_pool) \
  X(encoder_fc) X(latent_dim) X(decoder_width) X(decoder_base) X(critic_width) X(norm) \
  X(time_scale_s) X(dist_scale_m) X(speed_scale_mps) X(batch) X(lr) X(weight_decay) X(loss_scale) X(lr_schedule) \
  X(steps) X(gan_steps) X(pretrain_steps) X(n_critic) X(gan_lr) X(gan_optimizer) X(gan_clip) \
  X(gp_weight) X(gan_start_weight) X(gan_speed_weight) X(gan_mirror) X(max_speed_mps) \
  X(latent_steps) X(latent_tol) X(latent_lr) X(latent_init) X(latent_lambda) X(latent_lambda2) X(latent_batch) \
  X(alpha) X(lambda) X(lambda_start) X(lambda_warmup) X(penalty_norm) X(mixstyle_p) \
  X(mixstyle_alpha) X(dal_weight) X(diva_zd_dim) X(diva_zx_dim) X(diva_beta) X(diva_beta_warmup) \
  X(diva_alpha_d) X(diva_alpha_y) X(diva_recon_sigma) X(diva_recon_downsample) X(rip_k) \
  X(rip_steps) X(rip_lr) X(seed) X(threads) X(device) X(checkpoint_every)
// clang-format on
