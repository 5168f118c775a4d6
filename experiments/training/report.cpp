#include "experiments/training/report.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "experiments/io/figures.hpp"

namespace posetriage::experiments::training {

ClassificationMetrics classification_metrics(const std::vector<std::int64_t>& truth,
                                             const std::vector<std::int64_t>& predicted,
                                             const std::vector<std::string>& classes) {
  ClassificationMetrics m;
  m.classes = classes;
  const std::size_t k = classes.size();
  m.n = truth.size();
  m.confusion.assign(k, std::vector<std::size_t>(k, 0));
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ++m.confusion[static_cast<std::size_t>(truth[i])][static_cast<std::size_t>(predicted[i])];
    right += truth[i] == predicted[i];
  }
  m.accuracy = m.n ? static_cast<double>(right) / static_cast<double>(m.n) : 0.0;
  for (std::size_t c = 0; c < k; ++c) {
    std::size_t row = 0, column = 0;
    for (std::size_t j = 0; j < k; ++j) {
      row += m.confusion[c][j];
      column += m.confusion[j][c];
    }
    m.support.push_back(row);
    m.recall.push_back(row ? static_cast<double>(m.confusion[c][c]) / static_cast<double>(row)
                           : 0.0);
    m.precision.push_back(
        column ? static_cast<double>(m.confusion[c][c]) / static_cast<double>(column) : 0.0);
  }
  return m;
}

void write_confusion_png(const std::string& path, const ClassificationMetrics& m) {
  io::ConfusionFigure figure;
  figure.classes = m.classes;
  figure.counts = m.confusion;
  const int k = static_cast<int>(m.classes.size());
  io::write_confusion(path, figure, std::max(320, 160 + 90 * k), std::max(240, 90 + 90 * k));
}

void write_curves_png(const std::string& path,
                      const std::vector<core::learning::EpochReport>& history) {
  io::LinePanel loss, accuracy;
  loss.title = "training loss";
  loss.y_label = "loss";
  loss.series = {"training"};
  loss.values.resize(1);
  loss.y_min = 0.0;
  accuracy.title = "accuracy";
  accuracy.y_label = "accuracy";
  accuracy.series = {"training", "validation"};
  accuracy.values.resize(2);
  accuracy.y_min = 0.0;
  accuracy.y_max = 1.0;
  accuracy.grid = {0.5, 0.9, 1.0};
  for (const auto& e : history) {
    loss.values[0].push_back(e.loss);
    accuracy.values[0].push_back(e.train_accuracy);
    accuracy.values[1].push_back(e.val_accuracy);
  }
  io::write_lines(path, io::LineFigure{"epoch", {loss, accuracy}});
}

std::string metrics_markdown(const ClassificationMetrics& m) {
  std::ostringstream os;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.2f", 100.0 * m.accuracy);
  os << "accuracy " << buffer << " % of " << m.n << "\n\n| truth \\ predicted |";
  for (const auto& c : m.classes) os << " " << c << " |";
  os << " recall | precision | n |\n| --- |";
  for (std::size_t c = 0; c < m.classes.size(); ++c) os << " --- |";
  os << " --- | --- | --- |\n";
  for (std::size_t r = 0; r < m.classes.size(); ++r) {
    os << "| " << m.classes[r] << " |";
    for (std::size_t c = 0; c < m.classes.size(); ++c) os << " " << m.confusion[r][c] << " |";
    std::snprintf(buffer, sizeof(buffer), " %.2f %% | %.2f %% |", 100.0 * m.recall[r],
                  100.0 * m.precision[r]);
    os << buffer << " " << m.support[r] << " |\n";
  }
  return os.str();
}

nlohmann::json folder_names(const std::vector<std::string>& dirs) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& d : dirs) {
    std::filesystem::path p = std::filesystem::path(d).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "DIR/"
    names.push_back(p.filename().string());
  }
  return names;
}

}  // namespace posetriage::experiments::training
