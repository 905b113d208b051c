// The optimisers of a dgtrain run's stages (what each stage trains, with which optimiser) and
// the learning rate of each step (lr_schedule).
#include <cmath>
#include <numbers>

#include "trainer.hpp"

namespace dgkit::train::detail {

using torch::Tensor;

double Trainer::lr_factor(const Stage& st, std::int64_t step) const {
  if (o_.lr_schedule != LrSchedule::kCosine || st.steps <= 1) return 1.0;
  constexpr double kFloor = 0.05;
  const double p = double(step) / double(st.steps - 1);
  return kFloor + (1.0 - kFloor) * 0.5 * (1.0 + std::cos(std::numbers::pi * p));
}

std::vector<std::unique_ptr<torch::optim::Optimizer>> Trainer::make_optimizers(const Stage& st) {
  std::vector<std::unique_ptr<torch::optim::Optimizer>> opts;
  const int m = st.member;
  const auto adam = [&](std::vector<Tensor> p, double lr) {
    return std::make_unique<torch::optim::Adam>(std::move(p),
                                                torch::optim::AdamOptions(lr).weight_decay(w_.weight_decay));
  };
  switch (st.info.kind) {
    case StepKind::kGan:
      for (auto* mod :
           {static_cast<torch::nn::Module*>(net_->dec[0].get()), static_cast<torch::nn::Module*>(net_->critic.get())}) {
        if (o_.gan_optimizer == GanOptimizer::kRmsprop)
          opts.push_back(std::make_unique<torch::optim::RMSprop>(
              mod->parameters(), torch::optim::RMSpropOptions(o_.gan_lr).weight_decay(w_.weight_decay)));
        else
          opts.push_back(std::make_unique<torch::optim::Adam>(
              mod->parameters(), torch::optim::AdamOptions(o_.gan_lr).betas({0.5, 0.9}).weight_decay(w_.weight_decay)));
      }
      break;
    case StepKind::kDiva: opts.push_back(adam(net_->parameters(), o_.lr)); break;
    default: {
      std::vector<Tensor> p = net_->enc[m]->parameters();
      if (st.info.kind == StepKind::kRegress && st.info.train_decoder) {
        const auto d = net_->dec[m]->parameters();
        p.insert(p.end(), d.begin(), d.end());
      }
      if (st.info.kind == StepKind::kRegress && net_->domain) {
        const auto d = net_->domain->parameters();
        p.insert(p.end(), d.begin(), d.end());
      }
      opts.push_back(adam(std::move(p), o_.lr));
    }
  }
  return opts;
}

void set_lr(torch::optim::Optimizer& opt, double lr) {
  for (auto& g : opt.param_groups())
    if (auto* a = dynamic_cast<torch::optim::AdamOptions*>(&g.options())) a->lr(lr);
}

}  // namespace dgkit::train::detail
