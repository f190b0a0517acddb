// Model file: round trip, and refusal of truncated, corrupted, wrong-version and foreign files.
#include "exo/learning/model.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "exo/learning/rng.hpp"

namespace el = exo::learning;
namespace fs = std::filesystem;

namespace {

el::Model small_model() {
  el::Model m;
  m.config_name = "test.toml";
  m.config_text = "# test\n[x]\ny = 1\n";
  m.dmp_config_text = "[dmp]\nn_basis = 6\n";
  m.dmp.n_basis = 6;
  el::Rng rng(1);
  const int n = 12;
  m.dataset.query.resize(n, 2);
  m.dataset.theta.resize(n, 6);
  m.dataset.goal.resize(n);
  for (int i = 0; i < n; ++i) {
    m.dataset.query(i, 0) = 0.3 + 0.05 * i;
    m.dataset.query(i, 1) = 0.1 + 0.2 * rng.uniform();
    for (int j = 0; j < 6; ++j)
      m.dataset.theta(i, j) = std::sin(j * m.dataset.query(i, 0)) + m.dataset.query(i, 1);
    m.dataset.goal(i) = 0.4 + 0.1 * m.dataset.query(i, 0);
    m.dataset.labels.push_back("row" + std::to_string(i));
  }
  el::GprParams gp;
  gp.restarts = 1;
  m.gpr.fit(m.dataset.query, m.dataset.outputs(), gp);
  Eigen::MatrixXd S(200, 6);
  for (int i = 0; i < 200; ++i) {
    const double q[2] = {rng.uniform(0.3, 0.85), rng.uniform(0.1, 0.3)};
    double out[7];
    m.gpr.predict(q, out);
    for (int j = 0; j < 6; ++j) S(i, j) = out[j];
  }
  el::AeTrainParams ap;
  ap.hidden = {5, 4};
  ap.latent = 2;
  ap.epochs = 10;
  m.ae = el::train_autoencoder(S, ap, &m.ae_report);
  m.pca = el::PcaMap::fit(S, 2, 0.05);
  m.identity = el::IdentityMap::fit(S, 0.05);
  m.table1_L = {2, 4};
  m.table1_mse = {0.1, 0.05};
  return m;
}

std::vector<char> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void spit(const fs::path& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}

// Expects load_model to throw a ModelError whose message names the file and contains `what`.
void expect_refused(const fs::path& p, const std::string& what) {
  try {
    (void)el::load_model(p);
    ADD_FAILURE() << "accepted a bad file (" << what << ")";
  } catch (const el::ModelError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

}  // namespace

// Outside the anonymous namespace: the TEST_F classes derive from it (-Wsubobject-linkage in
// unity builds, where this file is included into a larger TU).
class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("exo_model_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = dir_ / "m.bin";
    model_ = small_model();
    el::save_model(model_, path_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, path_;
  el::Model model_;
};

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";  // CRC-32/ISO-HDLC check value
  EXPECT_EQ(el::crc32(reinterpret_cast<const unsigned char*>(s), 9), 0xCBF43926u);
}

TEST_F(ModelFile, RoundTripReproducesEveryComponent) {
  const el::Model m = el::load_model(path_);
  EXPECT_EQ(m.config_text, model_.config_text);
  EXPECT_EQ(m.dmp_config_text, model_.dmp_config_text);
  EXPECT_EQ(m.dataset.theta, model_.dataset.theta);
  EXPECT_EQ(m.dataset.labels, model_.dataset.labels);
  EXPECT_EQ(m.gpr.log_hyper(), model_.gpr.log_hyper());
  EXPECT_EQ(m.table1_mse, model_.table1_mse);
  const double q[2] = {0.5, 0.2};
  double a[7], b[7];
  EXPECT_EQ(m.gpr.predict(q, a), model_.gpr.predict(q, b));
  for (int j = 0; j < 7; ++j) EXPECT_EQ(a[j], b[j]);
  for (const char* kind : {"ae", "pca", "identity"}) {
    const auto& x = m.map(kind);
    const auto& y = model_.map(kind);
    ASSERT_EQ(x.latent_dim(), y.latent_dim());
    std::vector<double> z1(x.latent_dim()), z2(x.latent_dim()), t1(6), t2(6);
    x.encode({a, 6}, z1);
    y.encode({a, 6}, z2);
    EXPECT_EQ(z1, z2) << kind;
    x.decode(z1, t1);
    y.decode(z2, t2);
    EXPECT_EQ(t1, t2) << kind;
    for (std::size_t k = 0; k < x.latent_dim(); ++k) {
      EXPECT_EQ(x.latent_lo()[k], y.latent_lo()[k]);
      EXPECT_EQ(x.latent_hi()[k], y.latent_hi()[k]);
    }
  }
  EXPECT_THROW((void)m.map("nope"), std::invalid_argument);
}

TEST_F(ModelFile, RefusesTruncatedFiles) {
  const auto b = slurp(path_);
  for (std::size_t cut :
       {std::size_t{0}, std::size_t{10}, std::size_t{24}, b.size() / 2, b.size() - 1}) {
    spit(path_, std::vector<char>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(cut)));
    expect_refused(path_, "truncated");
  }
}

TEST_F(ModelFile, RefusesCorruptedPayload) {
  auto b = slurp(path_);
  for (std::size_t pos : {std::size_t{30}, b.size() / 2, b.size() - 3}) {
    auto c = b;
    c[pos] = static_cast<char>(c[pos] ^ 0x10);
    spit(path_, c);
    expect_refused(path_, "checksum mismatch");
  }
}

TEST_F(ModelFile, RefusesOtherVersionsAndForeignFiles) {
  auto b = slurp(path_);
  auto v = b;
  const std::uint32_t ver = el::kModelVersion + 1;
  std::memcpy(v.data() + 8, &ver, 4);
  spit(path_, v);
  expect_refused(path_, "version " + std::to_string(ver));
  auto f = b;
  f[0] = 'X';
  spit(path_, f);
  expect_refused(path_, "bad magic");
  auto t = b;
  t.push_back('\0');
  spit(path_, t);
  expect_refused(path_, "trailing bytes");
  expect_refused(dir_ / "missing.bin", "cannot open");
}
