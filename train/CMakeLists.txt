# dgkit::train_options — TrainOptions, the presets, config files, their rules, and the sample
# options they give dgkit::sample. Torch-free, so it is built whenever dgkit::sample is: the
# Python module reads dgtrain's presets and configs through it without LibTorch.
add_library(dgkit_train_options
  src/options.cpp
  src/options_check.cpp
  src/sample_options.cpp)
add_library(dgkit::train_options ALIAS dgkit_train_options)
target_include_directories(dgkit_train_options PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_train_options
  PUBLIC dgkit::core dgkit::sample nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_train_options train_options
  HEADERS dgkit/train/options.hpp dgkit/train/sample_options.hpp)

if(NOT DGKIT_BUILD_TRAIN)
  return()
endif()
# dgkit::train — models, losses, data loading and the training stages (LibTorch).
# Public headers are torch-free except nn.hpp; torch is confined to few translation units.
add_library(dgkit_train
  src/loader.cpp
  src/nn.cpp
  src/checkpoint.cpp
  src/net.cpp
  src/trainer.cpp
  src/trainer_optim.cpp
  src/steps.cpp
  src/latents.cpp
  src/evaluate.cpp
  src/predict.cpp
  src/dist.cpp)
add_library(dgkit::train ALIAS dgkit_train)
target_include_directories(dgkit_train PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_train
  PUBLIC dgkit::core dgkit::sample dgkit::train_options torch Threads::Threads
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_train train
  HEADERS dgkit/train/loader.hpp dgkit/train/nn.hpp dgkit/train/train.hpp)
