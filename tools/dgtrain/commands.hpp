#pragma once
#include <CLI/CLI.hpp>

namespace dgkit::train {
struct MethodInfo;
}

namespace dgkit::tools::dgtrain {
void add_predict(CLI::App& app);                             // dgtrain predict (command_predict.cpp)
void add_info(CLI::App& app);                                // dgtrain info (command_info.cpp)
void add_method(CLI::App& app, const train::MethodInfo& m);  // dgtrain METHOD (command_train.cpp)
void add_samples(CLI::App& app);                             // dgtrain samples (command_samples.cpp)
}  // namespace dgkit::tools::dgtrain
