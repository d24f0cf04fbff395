#include "agents/learning/torch_support.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/common/random.h"

// OpenBLAS's own thread setting (libopenblas0-pthread ships no header).
extern "C" void openblas_set_num_threads(int num_threads);

namespace ortamp::learning {

void useOneTorchThread() {
  at::set_num_threads(1);
  // LibTorch sizes its own pool but not OpenBLAS's (the pthread build would take every core for
  // a large product). This call also keeps OpenBLAS on the link line (CMakeLists.txt says why).
  openblas_set_num_threads(1);
  // The inter-op pool can be sized only once per process, before it is first used.
  static const bool once = [] {
    try {
      at::set_num_interop_threads(1);
    } catch (const c10::Error&) {
    }
    return true;
  }();
  (void)once;
}

MlpImpl::MlpImpl(int64_t inputs, int64_t hidden_units, int hidden_layers, int64_t outputs) {
  int64_t width = inputs;
  for (int l = 0; l < hidden_layers; ++l) {
    net_->push_back(torch::nn::Linear(width, hidden_units));
    net_->push_back(torch::nn::ReLU());
    width = hidden_units;
  }
  net_->push_back(torch::nn::Linear(width, outputs));
  register_module("net", net_);
}

torch::Tensor MlpImpl::forward(torch::Tensor x) { return net_->forward(x); }

torch::Tensor normalLogProb(const torch::Tensor& x, const torch::Tensor& mean,
                            const torch::Tensor& log_std) {
  const double log_sqrt_2pi = 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor z = (x - mean) * torch::exp(-log_std);
  return -0.5 * z * z - log_std - log_sqrt_2pi;
}

torch::Tensor tanhLogDetJacobian(const torch::Tensor& u) {
  return 2.0 * (std::log(2.0) - u - torch::nn::functional::softplus(-2.0 * u));
}

SquashedSample squashedGaussian(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& eps) {
  const torch::Tensor u = mean + torch::exp(log_std) * eps;
  SquashedSample s;
  s.action = torch::tanh(u);
  s.log_prob = (normalLogProb(u, mean, log_std) - tanhLogDetJacobian(u)).sum(-1);
  return s;
}

void standardNormals(std::mt19937_64& rng, int count, float* out) {
  for (int i = 0; i < count; i += 2) {
    // Box-Muller: two independent normals from two uniforms; 1 - u keeps the log finite.
    const double r = std::sqrt(-2.0 * std::log(1.0 - unitInterval(rng)));
    const double t = 2.0 * M_PI * unitInterval(rng);
    out[i] = static_cast<float>(r * std::cos(t));
    if (i + 1 < count) out[i + 1] = static_cast<float>(r * std::sin(t));
  }
}

torch::Tensor standardNormal(int64_t rows, int64_t cols, std::mt19937_64& rng) {
  std::vector<float> v(static_cast<size_t>(rows * cols));
  standardNormals(rng, static_cast<int>(v.size()), v.data());
  return torch::from_blob(v.data(), {rows, cols}, torch::kFloat32).clone();
}

int sampleCategorical(const float* probs, int n, std::mt19937_64& rng) {
  const double u = unitInterval(rng);
  double total = 0;
  for (int k = 0; k < n; ++k) total += static_cast<double>(probs[k]);
  double cumulative = 0;
  for (int k = 0; k < n; ++k) {
    cumulative += static_cast<double>(probs[k]);
    if (u * total < cumulative) return k;
  }
  return n - 1;  // rounding left the last sliver uncovered
}

void polyakUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const auto src = source.parameters();
  auto dst = target.parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].mul_(1.0 - tau).add_(src[i], tau);
}

void hardUpdate(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  const auto src = source.parameters();
  auto dst = target.parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

// ---- files ----

namespace {
const char* kFormat = "ortamp-learned-1";
}

void failRead(const std::string& path, const std::string& what) {
  std::string line = what.substr(0, what.find('\n'));
  throw UserError(path + ": not a usable file of this agent (" + line + ")");
}

void writeString(torch::serialize::OutputArchive& a, const std::string& key, const std::string& s) {
  a.write(key, c10::IValue(s));
}

std::string readString(torch::serialize::InputArchive& a, const std::string& key) {
  c10::IValue v;
  a.read(key, v);
  if (!v.isString()) throw c10::Error({__func__, __FILE__, __LINE__}, "'" + key + "' is no text");
  return v.toStringRef();
}

namespace {

// A vector as a 1-D tensor of its element type, and back.
template <typename T>
void writeVector(torch::serialize::OutputArchive& a, const std::string& key,
                 const std::vector<T>& v, torch::ScalarType type) {
  std::vector<T> copy = v;  // from_blob needs a mutable pointer; clone() owns the result
  a.write(key, torch::from_blob(copy.data(), {static_cast<int64_t>(copy.size())}, type).clone());
}

template <typename T>
std::vector<T> readVector(torch::serialize::InputArchive& a, const std::string& key,
                          torch::ScalarType type) {
  torch::Tensor t;
  a.read(key, t);
  t = t.contiguous().to(type);
  return std::vector<T>(t.data_ptr<T>(), t.data_ptr<T>() + t.numel());
}

}  // namespace

void writeFloats(torch::serialize::OutputArchive& a, const std::string& key,
                 const std::vector<float>& v) {
  writeVector(a, key, v, torch::kFloat32);
}

std::vector<float> readFloats(torch::serialize::InputArchive& a, const std::string& key) {
  return readVector<float>(a, key, torch::kFloat32);
}

void writeInts(torch::serialize::OutputArchive& a, const std::string& key,
               const std::vector<int64_t>& v) {
  writeVector(a, key, v, torch::kInt64);
}

std::vector<int64_t> readInts(torch::serialize::InputArchive& a, const std::string& key) {
  return readVector<int64_t>(a, key, torch::kInt64);
}

void writeRng(torch::serialize::OutputArchive& a, const std::string& key,
              const std::mt19937_64& r) {
  std::ostringstream out;
  out << r;
  writeString(a, key, out.str());
}

void readRng(torch::serialize::InputArchive& a, const std::string& key, std::mt19937_64* r) {
  std::istringstream in(readString(a, key));
  in >> *r;
  if (!in) throw c10::Error({__func__, __FILE__, __LINE__}, "'" + key + "' is no generator state");
}

namespace {
std::vector<std::vector<int64_t>> shapes(const torch::nn::Module& m) {
  std::vector<std::vector<int64_t>> out;
  for (const torch::Tensor& p : m.parameters()) out.push_back(p.sizes().vec());
  return out;
}
}  // namespace

void saveModule(const torch::nn::Module& m, torch::serialize::OutputArchive& archive,
                const std::string& key) {
  torch::serialize::OutputArchive nested;
  m.save(nested);
  archive.write(key, nested);
}

void loadModule(torch::nn::Module& m, torch::serialize::InputArchive& archive,
                const std::string& key, const std::string& path) {
  const auto before = shapes(m);
  readOrFail(path, [&] {
    torch::serialize::InputArchive nested;
    archive.read(key, nested);
    m.load(nested);
  });
  if (shapes(m) != before) failRead(path, "'" + key + "' has other layer sizes");
}

void writeHeader(torch::serialize::OutputArchive& archive, const FileHeader& header) {
  writeString(archive, "kind", header.kind);
  writeString(archive, "agent", header.agent);
  writeInts(archive, "num_objects", {header.num_objects});
}

namespace {

// FNV-1a, 64 bits: the file's own check that no byte changed (the zip inside has no checksum
// LibTorch verifies on read, so a flipped byte in a tensor would load silently).
uint64_t fnv1a(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

FileHeader openArchive(torch::serialize::InputArchive& archive, const std::string& path,
                       const FileHeader& expect) {
  const FileHeader h = openArchiveOfAnyKind(archive, path, expect);
  if (h.kind != expect.kind)
    throw UserError(path + ": a " + h.kind + " file where a " + expect.kind + " is expected" +
                    (expect.kind == "model" ? " (give the model.pt beside it)" : ""));
  return h;
}

FileHeader openArchiveOfAnyKind(torch::serialize::InputArchive& archive, const std::string& path,
                                const FileHeader& expect_any_kind) {
  FileHeader expect = expect_any_kind;
  if (expect.kind.empty()) expect.kind = "model or checkpoint";  // for the messages
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": no such file (or not readable)");
  std::string first;
  std::getline(in, first);
  std::stringstream rest;
  rest << in.rdbuf();
  const std::string bytes = rest.str();
  unsigned long long size = 0, hash = 0;
  char magic[32] = {0};
  if (std::sscanf(first.c_str(), "%31s %llu %llx", magic, &size, &hash) != 3 ||
      std::string(magic) != kFormat)
    throw UserError(path + ": not a " + expect.kind +
                    " file of ORTAMP-Bench (truncated or corrupt)");
  if (bytes.size() != size)
    throw UserError(path + ": cut short or grown (" + std::to_string(bytes.size()) + " of " +
                    std::to_string(size) + " bytes: truncated or corrupt)");
  if (fnv1a(bytes) != hash) throw UserError(path + ": its checksum does not match (corrupt)");
  try {
    archive.load_from(bytes.data(), bytes.size());
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    throw UserError(path + ": not a readable " + expect.kind +
                    " file (truncated or corrupt: " + what.substr(0, what.find('\n')) + ")");
  }
  FileHeader h;
  readOrFail(path, [&] {
    h.kind = readString(archive, "kind");
    h.agent = readString(archive, "agent");
    const std::vector<int64_t> n = readInts(archive, "num_objects");
    if (n.size() != 1) throw c10::Error({__func__, __FILE__, __LINE__}, "bad num_objects");
    h.num_objects = static_cast<int>(n[0]);
  });
  if (h.agent != expect.agent)
    throw UserError(path + ": a " + h.kind + " of agent '" + h.agent + "', not of '" +
                    expect.agent + "'");
  if (expect.num_objects > 0 && h.num_objects != expect.num_objects)
    throw UserError(path + ": a " + h.kind + " for N = " + std::to_string(h.num_objects) +
                    ", not for N = " + std::to_string(expect.num_objects));
  return h;
}

void saveArchiveAtomically(torch::serialize::OutputArchive& archive, const std::string& path) {
  std::ostringstream zip;
  try {
    archive.save_to(zip);
  } catch (const c10::Error& e) {
    throw UserError(path + ": cannot write (" + std::string(e.what_without_backtrace()) + ")");
  }
  const std::string bytes = zip.str();
  char first[96];
  std::snprintf(first, sizeof first, "%s %zu %016llx\n", kFormat, bytes.size(),
                static_cast<unsigned long long>(fnv1a(bytes)));
  writeFileAtomically(path, first + bytes);
}

void writeReplay(torch::serialize::OutputArchive& a, const ReplayBuffer& replay) {
  const ReplayBuffer::Storage& r = replay.storage();
  writeInts(a, "replay_dims", {r.capacity, r.state_dim, r.continuous_dim, r.next, r.size});
  writeFloats(a, "replay_state", r.state);
  writeFloats(a, "replay_next_state", r.next_state);
  writeFloats(a, "replay_continuous", r.continuous);
  writeFloats(a, "replay_reward", r.reward);
  writeFloats(a, "replay_terminal", r.terminal);
  writeInts(a, "replay_discrete", r.discrete);
}

void readReplay(torch::serialize::InputArchive& a, const std::string& path, ReplayBuffer* replay) {
  ReplayBuffer::Storage r;
  readOrFail(path, [&] {
    const std::vector<int64_t> dims = readInts(a, "replay_dims");
    if (dims.size() != 5) throw c10::Error({__func__, __FILE__, __LINE__}, "bad replay dims");
    r.capacity = static_cast<int>(dims[0]);
    r.state_dim = static_cast<int>(dims[1]);
    r.continuous_dim = static_cast<int>(dims[2]);
    r.next = static_cast<int>(dims[3]);
    r.size = static_cast<int>(dims[4]);
    r.state = readFloats(a, "replay_state");
    r.next_state = readFloats(a, "replay_next_state");
    r.continuous = readFloats(a, "replay_continuous");
    r.reward = readFloats(a, "replay_reward");
    r.terminal = readFloats(a, "replay_terminal");
    r.discrete = readInts(a, "replay_discrete");
  });
  try {
    replay->restore(std::move(r));
  } catch (const UserError& e) {
    failRead(path, e.what());
  }
}

void writeOptimizer(torch::serialize::OutputArchive& a, const std::string& key,
                    const torch::optim::Optimizer& optimizer) {
  torch::serialize::OutputArchive nested;
  optimizer.save(nested);
  a.write(key, nested);
}

void readOptimizer(torch::serialize::InputArchive& a, const std::string& key,
                   torch::optim::Optimizer* optimizer) {
  torch::serialize::InputArchive nested;
  a.read(key, nested);
  optimizer->load(nested);
}

void writeTrainingState(torch::serialize::OutputArchive& a, const std::mt19937_64& rng,
                        int64_t env_steps, int64_t updates, const ReplayBuffer& replay) {
  writeRng(a, "train_rng", rng);
  writeInts(a, "counters", {env_steps, updates});
  writeReplay(a, replay);
}

void readTrainingState(torch::serialize::InputArchive& a, const std::string& path,
                       std::mt19937_64* rng, int64_t* env_steps, int64_t* updates,
                       ReplayBuffer* replay) {
  readOrFail(path, [&] {
    readRng(a, "train_rng", rng);
    const std::vector<int64_t> counters = readInts(a, "counters");
    if (counters.size() != 2) throw c10::Error({__func__, __FILE__, __LINE__}, "bad counters");
    *env_steps = counters[0];
    *updates = counters[1];
  });
  readReplay(a, path, replay);
}

void writeSacParts(torch::serialize::OutputArchive& a, const SacParts& p) {
  saveModule(*p.q1, a, "q1");
  saveModule(*p.q2, a, "q2");
  saveModule(*p.q1_target, a, "q1_target");
  saveModule(*p.q2_target, a, "q2_target");
  a.write("log_alpha_d", p.log_alpha_d->detach().clone());
  a.write("log_alpha_c", p.log_alpha_c->detach().clone());
  writeOptimizer(a, "actor_opt", *p.actor_opt);
  writeOptimizer(a, "critic_opt", *p.critic_opt);
  writeOptimizer(a, "alpha_d_opt", *p.alpha_d_opt);
  writeOptimizer(a, "alpha_c_opt", *p.alpha_c_opt);
}

void readSacParts(torch::serialize::InputArchive& a, const std::string& path, const SacParts& p) {
  loadModule(*p.q1, a, "q1", path);
  loadModule(*p.q2, a, "q2", path);
  loadModule(*p.q1_target, a, "q1_target", path);
  loadModule(*p.q2_target, a, "q2_target", path);
  readOrFail(path, [&] {
    torch::NoGradGuard no_grad;
    torch::Tensor t;
    a.read("log_alpha_d", t);
    p.log_alpha_d->copy_(t.reshape({1}));
    a.read("log_alpha_c", t);
    p.log_alpha_c->copy_(t.reshape({1}));
    readOptimizer(a, "actor_opt", p.actor_opt);
    readOptimizer(a, "critic_opt", p.critic_opt);
    readOptimizer(a, "alpha_d_opt", p.alpha_d_opt);
    readOptimizer(a, "alpha_c_opt", p.alpha_c_opt);
  });
}

}  // namespace ortamp::learning
