#include "experiments/config/train_config.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

std::vector<std::string> read_list(YamlReader& r, const std::string& key,
                                   std::vector<std::string> fallback) {
  if (!r.has(key)) return fallback;
  const YAML::Node list = r.take(key);
  if (!list.IsSequence()) r.fail(key, "must be a list");
  std::vector<std::string> out;
  for (const auto& item : list) out.push_back(r.convert<std::string>(item, key));
  return out;
}

template <typename T>
std::string list_text(const std::vector<T>& items) {
  std::ostringstream os;
  os << "[";
  for (std::size_t i = 0; i < items.size(); ++i) os << (i ? ", " : "") << items[i];
  os << "]";
  return os.str();
}

}  // namespace

namespace {
TrainConfig read_train_config(YamlReader root, const std::string& kind);
}

TrainConfig load_train_config(const std::string& file, const std::string& kind) {
  return read_train_config(YamlReader::load_file(file), kind);
}

TrainConfig parse_train_config(const std::string& yaml, const std::string& where,
                               const std::string& kind) {
  return read_train_config(YamlReader::load_text(yaml, where), kind);
}

namespace {

TrainConfig read_train_config(YamlReader root, const std::string& kind) {
  TrainConfig c;
  c.kind = kind;
  if (kind == "detector") {
    c.architecture.name = "mlp";
  } else if (kind == "attributor") {
    c.architecture.name = "pointbert";
  } else {
    c.architecture.name = "reconstructor";
    c.architecture.groups = 128;
    c.architecture.depth = 3;
    c.architecture.knn = 16;
    c.architecture.drop_path = 0.0;
  }
  {
    YamlReader m = root.section("model");
    m.read("architecture", c.architecture.name)
        .read("dropout", c.architecture.dropout)
        .read("knn", c.architecture.knn)
        .read("groups", c.architecture.groups)
        .read("group_size", c.architecture.group_size)
        .read("width", c.architecture.width)
        .read("depth", c.architecture.depth)
        .read("heads", c.architecture.heads)
        .read("drop_path", c.architecture.drop_path)
        .read("decoder_depth", c.architecture.decoder_depth)
        .read("proxies", c.architecture.proxies)
        .read("propagation", c.architecture.propagation);
    if (m.has("hidden")) {
      const YAML::Node list = m.take("hidden");
      if (!list.IsSequence()) m.fail("hidden", "must be a list of layer widths");
      c.architecture.hidden.clear();
      for (const auto& item : list) c.architecture.hidden.push_back(m.convert<int>(item, "hidden"));
      for (const int h : c.architecture.hidden) {
        if (h < 1 || h > 4096) m.fail("hidden", "widths must be in [1, 4096]");
      }
    }
    const bool cloud = c.architecture.name == "pointnet" || c.architecture.name == "dgcnn" ||
                       c.architecture.name == "pointbert";
    if (kind == "detector" && c.architecture.name != "mlp")
      m.fail("architecture", "the detector is an mlp");
    if (kind == "attributor" && !cloud)
      m.fail("architecture", "must be pointnet, dgcnn or pointbert");
    if (kind == "reconstructor" && c.architecture.name != "reconstructor")
      m.fail("architecture", "must be reconstructor");
    if (!(c.architecture.dropout >= 0.0 && c.architecture.dropout < 1.0))
      m.fail("dropout", "must be in [0, 1)");
    if (!(c.architecture.drop_path >= 0.0 && c.architecture.drop_path < 1.0))
      m.fail("drop_path", "must be in [0, 1)");
    m.finish();
  }
  {
    YamlReader l = root.section("labels");
    l.read("source", c.label_source)
        .read("adds_threshold", c.adds_threshold)
        .read("points", c.points);
    l.read("model_points", c.model_points);
    using core::pipeline::AttributorInput;
    l.read_choice<AttributorInput>(
        "input", c.input,
        {{"cloud", AttributorInput::cloud}, {"cloud_residual", AttributorInput::cloud_residual}});
    if (kind != "attributor" && c.input != core::pipeline::AttributorInput::cloud)
      l.fail("input", "is an attributor setting");
    using core::pipeline::DetectorInput;
    l.read_choice<DetectorInput>("features", c.features,
                                 {{"metrics", DetectorInput::metrics},
                                  {"scale_free", DetectorInput::scale_free},
                                  {"metrics_scale", DetectorInput::metrics_scale}});
    if (kind != "detector" && c.features != DetectorInput::metrics)
      l.fail("features", "is a detector setting");
    c.classes = read_list(l, "classes", c.classes);
    c.cases = read_list(l, "cases", c.cases);
    if (c.model_points < 16 || c.model_points > 100000)
      l.fail("model_points", "must be in [16, 100000]");
    for (const std::string& name : c.cases) {
      if (name != "none" && name != "noise" && name != "bad_init" && name != "occlusion") {
        l.fail("cases", "'" + name + "' is not an error case (none, noise, bad_init, occlusion)");
      }
    }
    if (c.cases.empty()) l.fail("cases", "name at least one error case");
    if (c.label_source != "grasp" && c.label_source != "adds")
      l.fail("source", "must be grasp or adds");
    if (!(c.adds_threshold > 0.0)) l.fail("adds_threshold", "must be positive (m)");
    if (c.points < 32 || c.points > 100000) l.fail("points", "must be in [32, 100000]");
    for (const std::string& name : c.classes) {
      if (name != "none" && name != "noise" && name != "bad_init" && name != "occlusion") {
        l.fail("classes", "'" + name + "' is not an error case (none, noise, bad_init, occlusion)");
      }
    }
    if (c.classes.size() < 2) l.fail("classes", "name at least two error cases");
    l.finish();
  }
  {
    YamlReader s = root.section("split");
    s.read("validation", c.validation).read("test", c.test).read("seed", c.split_seed);
    c.unseen_objects = read_list(s, "unseen_objects", {});
    if (!(c.validation > 0.0 && c.test >= 0.0 && c.validation + c.test < 0.9)) {
      s.fail("validation", "validation > 0, test >= 0 and together below 0.9");
    }
    s.finish();
  }
  {
    YamlReader t = root.section("training");
    t.read("epochs", c.epochs)
        .read("batch_size", c.batch_size)
        .read("learning_rate", c.learning_rate)
        .read("weight_decay", c.weight_decay)
        .read("seed", c.seed)
        .read("threads", c.threads)
        .read("epoch_size", c.epoch_size)
        .read("init", c.init);
    if (c.epochs < 1 || c.epochs > 10000) t.fail("epochs", "must be in [1, 10000]");
    if (c.batch_size < 2 || c.batch_size > 4096) t.fail("batch_size", "must be in [2, 4096]");
    if (!(c.learning_rate > 0.0 && c.learning_rate < 1.0))
      t.fail("learning_rate", "must be in (0, 1)");
    if (!(c.weight_decay >= 0.0)) t.fail("weight_decay", "must be >= 0");
    if (c.threads < 0 || c.threads > 256)
      t.fail("threads", "must be in [0, 256] (0: LibTorch's default)");
    if (c.epoch_size < 0) t.fail("epoch_size", "must be >= 0");
    if (!c.init.empty() && kind != "reconstructor")
      t.fail("init", "fine-tuning from a model file is supported for the reconstructor only");
    if (t.has("curriculum")) {
      const YAML::Node list = t.take("curriculum");
      if (!list.IsSequence() || list.size() == 0)
        t.fail("curriculum", "must be a list of {epoch, weights}");
      for (const auto& item : list) {
        if (!item.IsMap() || !item["epoch"] || !item["weights"] || !item["weights"].IsSequence()) {
          t.fail("curriculum", "every point is {epoch: E, weights: [w per --data folder]}");
        }
        CurriculumPoint p;
        p.epoch = t.convert<int>(item["epoch"], "curriculum.epoch");
        for (const auto& w : item["weights"])
          p.weights.push_back(t.convert<double>(w, "curriculum.weights"));
        for (const double w : p.weights) {
          if (!(w >= 0.0) || !std::isfinite(w))
            t.fail("curriculum.weights", "must be finite and >= 0");
        }
        if (!c.curriculum.empty() && p.epoch <= c.curriculum.back().epoch)
          t.fail("curriculum", "epochs must increase");
        if (!c.curriculum.empty() && p.weights.size() != c.curriculum.front().weights.size()) {
          t.fail("curriculum", "every point needs the same number of weights");
        }
        c.curriculum.push_back(p);
      }
    }
    t.finish();
  }
  {
    YamlReader a = root.section("augment");
    a.read("rotate", c.rotate)
        .read("scale", c.scale)
        .read("jitter", c.jitter)
        .read("dropout", c.dropout);
    if (!(c.rotate >= 0.0 && c.rotate <= M_PI + 1e-9)) a.fail("rotate", "must be in [0, pi] rad");
    if (!(c.scale >= 0.0 && c.scale < 0.5)) a.fail("scale", "must be in [0, 0.5)");
    if (!(c.jitter >= 0.0 && c.jitter < 0.2)) a.fail("jitter", "must be in [0, 0.2)");
    if (!(c.dropout >= 0.0 && c.dropout < 0.9)) a.fail("dropout", "must be in [0, 0.9)");
    a.finish();
  }
  {
    YamlReader th = root.section("threshold");
    th.read("false_accept_cost", c.false_accept_cost)
        .read("false_reject_cost", c.false_reject_cost);
    if (!(c.false_accept_cost > 0.0) || !(c.false_reject_cost > 0.0))
      th.fail("false_accept_cost", "costs must be positive");
    th.finish();
  }
  root.finish();
  c.yaml = to_yaml(c);
  return c;
}

}  // namespace

std::string to_yaml(const TrainConfig& c) {
  std::ostringstream os;
  os.precision(10);
  const auto& a = c.architecture;
  os << "model:\n  architecture: " << a.name << "\n  hidden: " << list_text(a.hidden)
     << "\n  dropout: " << a.dropout << "\n  knn: " << a.knn << "\n  groups: " << a.groups
     << "\n  group_size: " << a.group_size << "\n  width: " << a.width << "\n  depth: " << a.depth
     << "\n  heads: " << a.heads << "\n  drop_path: " << a.drop_path
     << "\n  decoder_depth: " << a.decoder_depth << "\n  proxies: " << a.proxies
     << "\n  propagation: " << a.propagation << "\n";
  os << "labels:\n  source: " << c.label_source << "\n  adds_threshold: " << c.adds_threshold
     << "\n  classes: " << list_text(c.classes) << "\n  points: " << c.points
     << "\n  model_points: " << c.model_points << "\n  cases: " << list_text(c.cases)
     << "\n  input: " << core::pipeline::to_string(c.input)
     << "\n  features: " << core::pipeline::to_string(c.features) << "\n";
  os << "split:\n  validation: " << c.validation << "\n  test: " << c.test
     << "\n  unseen_objects: " << list_text(c.unseen_objects) << "\n  seed: " << c.split_seed
     << "\n";
  os << "training:\n  epochs: " << c.epochs << "\n  batch_size: " << c.batch_size
     << "\n  learning_rate: " << c.learning_rate << "\n  weight_decay: " << c.weight_decay
     << "\n  seed: " << c.seed << "\n  threads: " << c.threads << "\n  epoch_size: " << c.epoch_size
     << "\n";
  if (!c.curriculum.empty()) {
    os << "  curriculum:\n";
    for (const auto& p : c.curriculum)
      os << "    - {epoch: " << p.epoch << ", weights: " << list_text(p.weights) << "}\n";
  }
  os << "augment:\n  rotate: " << c.rotate << "\n  scale: " << c.scale << "\n  jitter: " << c.jitter
     << "\n  dropout: " << c.dropout << "\n";
  os << "threshold:\n  false_accept_cost: " << c.false_accept_cost
     << "\n  false_reject_cost: " << c.false_reject_cost << "\n";
  return os.str();
}

}  // namespace posetriage::experiments::config
