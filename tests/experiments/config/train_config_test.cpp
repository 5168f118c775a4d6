// Training configs: the shipped ones read, fine-tuning (training.init) only where it is built,
// and bad values refused naming the key.

#include "experiments/config/train_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace posetriage::experiments::config {
namespace {

std::string error_of(const std::string& yaml, const std::string& kind) {
  try {
    parse_train_config(yaml, "test.yaml", kind);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, TheShippedConfigsRead) {
  const std::string dir = std::string(POSETRIAGE_SOURCE_DIR) + "/configs/";
  EXPECT_NO_THROW(load_train_config(dir + "train_detector.yaml", "detector"));
  EXPECT_NO_THROW(load_train_config(dir + "train_attributor.yaml", "attributor"));
  EXPECT_NO_THROW(load_train_config(dir + "train_reconstructor.yaml", "reconstructor"));
  const TrainConfig wide =
      load_train_config(dir + "train_reconstructor_wide.yaml", "reconstructor");
  EXPECT_EQ(wide.init, "models/reconstructor.pt");
  EXPECT_TRUE(load_train_config(dir + "train_reconstructor.yaml", "reconstructor").init.empty());
}

TEST(TrainConfig, FineTuningIsTheReconstructorsOnly) {
  EXPECT_EQ(parse_train_config("training:\n  init: a.pt\n", "test.yaml", "reconstructor").init,
            "a.pt");
  for (const char* kind : {"detector", "attributor"}) {
    const std::string e = error_of("training:\n  init: a.pt\n", kind);
    EXPECT_NE(e.find("training.init"), std::string::npos) << kind << ": " << e;
  }
  EXPECT_NE(error_of("training:\n  epochs: 0\n", "reconstructor").find("training.epochs"),
            std::string::npos);
}

}  // namespace
}  // namespace posetriage::experiments::config
