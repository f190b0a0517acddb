// `exo train`: the offline pipeline (demos → DMP → GPR → augmentation → autoencoder → model
// file), optionally with the latent-size sweep of the paper's Table I.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "exo/learning/train_pipeline.hpp"

namespace {

namespace el = exo::learning;

std::vector<std::size_t> parse_list(const std::string& s) {
  std::vector<std::size_t> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t pos = 0;
    const long v = std::stol(item, &pos);
    if (pos != item.size() || v < 1 || v > 64)
      throw std::invalid_argument("--sweep-latent: '" + item + "' is not a latent size 1..64");
    out.push_back(static_cast<std::size_t>(v));
  }
  return out;
}

void write_table1(const el::TrainResult& r, const std::filesystem::path& dir) {
  {
    std::ofstream j(dir / "table1.json");
    j.precision(8);
    j << "{\n  \"L\": [";
    for (std::size_t i = 0; i < r.sweep.size(); ++i) j << (i ? ", " : "") << r.sweep[i].L;
    j << "],\n  \"mse\": [";
    for (std::size_t i = 0; i < r.sweep.size(); ++i) j << (i ? ", " : "") << r.sweep[i].mse_ae;
    j << "],\n  \"mse_pca\": [";
    for (std::size_t i = 0; i < r.sweep.size(); ++i) j << (i ? ", " : "") << r.sweep[i].mse_pca;
    j << "],\n  \"paper_L\": [2, 4, 6, 8, 10],\n  \"paper_mse\": [0.0454, 0.0195, 0.0162, 0.0114, "
         "0.0057],\n  \"n_test\": "
      << r.n_test
      << ",\n  \"normalisation\": \"mean over held-out synthetic samples and DMP weights of the "
         "squared reconstruction error, each weight z-scored with the training split's mean and "
         "standard deviation\"\n}\n";
  }
  std::ofstream md(dir / "table1.md");
  md << "# Table I: autoencoder reconstruction error vs latent size\n\n"
     << "MSE_θ = mean over " << r.n_test
     << " held-out synthetic DMP weight vectors and their weights of (θ̃ − θ)², each weight "
        "z-scored with the training split's mean and standard deviation. PCA: the same L "
        "leading components of the same training split.\n\n"
     << "| L | MSE_θ (ours, AE) | MSE_θ (ours, PCA) | MSE_θ (paper) | epochs (best) |\n"
     << "|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& row : r.sweep) {
    std::string paper = "–";
    for (int i = 0; i < 5; ++i)
      if (static_cast<double>(row.L) == el::kPaperTable1L[i]) {
        std::snprintf(buf, sizeof buf, "%.4f", el::kPaperTable1Mse[i]);
        paper = buf;
      }
    std::snprintf(buf, sizeof buf, "| %zu | %.4g | %.4g | %s | %zu (%zu) |\n", row.L, row.mse_ae,
                  row.mse_pca, paper.c_str(), row.report.epochs_run, row.report.best_epoch);
    md << buf;
  }
}

int cmd_train(int argc, char** argv) {
  CLI::App app{"exo train: demos -> DMP -> GPR -> augmentation -> autoencoder -> model file"};
  std::string config = exo::app::config_dir() + "/train.toml";
  std::string out = exo::app::config_dir() + "/models/exo_model.bin";
  std::string sweep;
  bool quiet = false;
  app.add_option("--config", config, "training config (TOML)")->capture_default_str();
  app.add_option("--out", out, "model file to write")->capture_default_str();
  app.add_option("--sweep-latent", sweep, "latent sizes for Table I, e.g. 2,4,6,8,10");
  app.add_flag("--quiet", quiet, "no progress display");
  std::vector<std::string> overrides;
  app.add_option("--set", overrides,
                 "override a training key, section.key=value in TOML syntax (repeatable; paths "
                 "stay relative to the config file), e.g. --set 'demos.trials=\"T01,T05,T08\"'");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto doc = exo::cfg::Document::load(config);
  for (const auto& o : overrides) doc.set(o);
  auto root = doc.root();
  const el::TrainParams params = el::load_train(root);
  const auto L = parse_list(sweep);

  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::string last_stage;
  const el::TrainProgress progress = [&](const std::string& stage, double frac,
                                         const std::string& msg) {
    if (quiet) return;
    if (stage != last_stage && !last_stage.empty()) std::fputc('\n', stderr);
    last_stage = stage;
    const int width = 20;
    const int fill = static_cast<int>(frac * width + 0.5);
    std::fprintf(stderr, "\r[%6.1fs] %-10s [%.*s%*s] %s\033[K", elapsed(), stage.c_str(), fill,
                 "####################", width - fill, "", msg.c_str());
    std::fflush(stderr);
  };
  const el::TrainResult r = el::train_pipeline(params, config, L, progress);
  if (!quiet) std::fputc('\n', stderr);

  const std::filesystem::path model_path(out);
  if (model_path.has_parent_path()) std::filesystem::create_directories(model_path.parent_path());
  el::save_model(r.model, model_path);
  std::printf("model: %s (%ju bytes), %zu demonstrations, %zu synthetic samples, L = %zu\n",
              model_path.string().c_str(),
              static_cast<std::uintmax_t>(std::filesystem::file_size(model_path)),
              r.model.dataset.size(),
              r.synthetic.theta.rows() > 0 ? static_cast<std::size_t>(r.synthetic.theta.rows()) : 0,
              r.model.ae.latent_dim());
  std::printf("held-out MSE (z-scored weights): AE %.4g, PCA %.4g\n", r.test_mse_ae,
              r.test_mse_pca);
  if (!r.sweep.empty()) {
    const auto dir =
        model_path.has_parent_path() ? model_path.parent_path() : std::filesystem::path(".");
    write_table1(r, dir);
    std::printf("Table I (L: ours AE / PCA / paper):\n");
    for (const auto& row : r.sweep) {
      double paper = -1;
      for (int i = 0; i < 5; ++i)
        if (static_cast<double>(row.L) == el::kPaperTable1L[i]) paper = el::kPaperTable1Mse[i];
      std::printf("  L=%2zu  %.4f / %.4f / %s\n", row.L, row.mse_ae, row.mse_pca,
                  paper < 0 ? "-" : std::to_string(paper).substr(0, 6).c_str());
    }
    std::printf("wrote %s and %s\n", (dir / "table1.json").string().c_str(),
                (dir / "table1.md").string().c_str());
  }
  std::printf("total %.1f s\n", elapsed());
  return 0;
}

}  // namespace

EXO_COMMAND("train", "offline pipeline: demos -> DMP -> GPR -> AE -> model file (+ Table I)",
            cmd_train);
