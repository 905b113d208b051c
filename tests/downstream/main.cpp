// cv_ade DATASET: reads a dgkit dataset with the installed dgkit::core and scores the
// constant-velocity baseline on it with dgkit::metrics; prints one line that the test compares
// with the installed `dgeval --ade --baseline cv --format csv` on the same dataset.
#include <iostream>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/metrics/ade.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: cv_ade DATASET\n";
    return 2;
  }
  try {
    const dgkit::Dataset ds = dgkit::read_dataset(argv[1]);
    dgkit::metrics::EvalOptions eo;
    const auto preds = dgkit::metrics::predict_constant_velocity(ds, eo.future);
    const auto r = dgkit::metrics::evaluate(ds, preds, eo);
    std::size_t frames = 0;
    for (const auto& s : ds.sequences) frames += s.frames.size();
    std::cout << "dgkit " << dgkit::kVersion << ": " << ds.sequences.size() << " sequences, " << frames
              << " frames; cv ade " << dgkit::text::format_double(r.all.ade) << " fde "
              << dgkit::text::format_double(r.all.fde) << " scored " << r.all.scored << "\n";
  } catch (const dgkit::DataError& e) {
    std::cerr << "cv_ade: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
