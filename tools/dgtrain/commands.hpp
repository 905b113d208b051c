#pragma once
#include <CLI/CLI.hpp>

namespace dgkit::tools::dgtrain {
void add_predict(CLI::App& app);  // dgtrain predict (command_predict.cpp)
void add_info(CLI::App& app);     // dgtrain info
void add_samples(CLI::App& app);  // dgtrain samples (command_samples.cpp)
}  // namespace dgkit::tools::dgtrain
