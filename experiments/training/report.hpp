#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/learning/network.hpp"

namespace posetriage::experiments::training {

/// Accuracy, per-class precision and recall, and the confusion matrix (rows: truth, columns:
/// prediction) of one evaluation set.
struct ClassificationMetrics {
  std::vector<std::string> classes;
  std::size_t n = 0;
  double accuracy = 0.0;
  std::vector<double> precision, recall;
  std::vector<std::size_t> support;
  std::vector<std::vector<std::size_t>> confusion;
};

ClassificationMetrics classification_metrics(const std::vector<std::int64_t>& truth,
                                             const std::vector<std::int64_t>& predicted,
                                             const std::vector<std::string>& classes);

/// The confusion matrix as a PNG (experiments/io/figures.hpp): cells shaded by the row share,
/// counts written in them, the class names on both axes.
void write_confusion_png(const std::string& path, const ClassificationMetrics& metrics);

/// Training curves as a PNG: the loss (left panel) and the training and validation accuracy (right
/// panel, grid lines at 50, 90 and 100 %) over the epochs. An empty history is refused.
void write_curves_png(const std::string& path,
                      const std::vector<core::learning::EpochReport>& history);

/// The last component of each folder path: reports and model files travel, the paths they were
/// made on do not.
nlohmann::json folder_names(const std::vector<std::string>& dirs);

/// The confusion matrix and per-class figures as a Markdown table.
std::string metrics_markdown(const ClassificationMetrics& metrics);

}  // namespace posetriage::experiments::training
