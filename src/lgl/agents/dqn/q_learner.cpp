#include "lgl/agents/dqn/q_learner.hpp"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <utility>

#include "lgl/agents/dqn/rng.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/hash.hpp"

namespace lgl::agents::dqn {
namespace {

torch::nn::Sequential make_mlp(std::int64_t in, const std::vector<int>& arch, std::int64_t out) {
  torch::nn::Sequential net;
  std::int64_t width = in;
  for (int h : arch) {
    net->push_back(torch::nn::Linear(width, h));
    net->push_back(torch::nn::ReLU());
    width = h;
  }
  net->push_back(torch::nn::Linear(width, out));
  return net;
}

// nn.Linear's default init (kaiming_uniform with a = sqrt(5), and the bias rule) is U(+-1/sqrt(fan_in))
// for both; drawn here from an explicit generator instead of libtorch's global one.
void init_uniform(torch::nn::Sequential& net, std::uint64_t seed) {
  Rng rng(seed);
  torch::NoGradGuard no_grad;
  for (auto& module : net->children()) {
    auto* linear = module->as<torch::nn::Linear>();
    if (linear == nullptr) continue;
    const double bound = 1.0 / std::sqrt(static_cast<double>(linear->options.in_features()));
    auto fill = [&](torch::Tensor& t) {
      torch::Tensor flat = t.view({-1});
      float* d = flat.data_ptr<float>();
      for (std::int64_t i = 0; i < flat.numel(); ++i) d[i] = static_cast<float>((2.0 * uniform01(rng) - 1.0) * bound);
    };
    fill(linear->weight);
    fill(linear->bias);
  }
}

torch::Tensor wrap(std::span<const float> v, std::int64_t rows, std::int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32);
}

}  // namespace

struct QLearner::Impl {
  std::size_t obs_dim;
  int n_actions;
  DqnParams params;
  mutable torch::nn::Sequential q{nullptr}, target{nullptr};  // forward() is non-const in libtorch
  std::unique_ptr<torch::optim::Adam> opt;

  Impl(std::size_t d, int a, const DqnParams& p, std::uint64_t seed) : obs_dim(d), n_actions(a), params(p) {
    validate(p);
    if (d == 0 || a < 1) throw InputError("DQN: obs_dim and n_actions must be >= 1");
    q = make_mlp(static_cast<std::int64_t>(d), p.net_arch, a);
    target = make_mlp(static_cast<std::int64_t>(d), p.net_arch, a);
    init_uniform(q, seed);
    copy_to_target(1.0);
    for (auto& t : target->parameters()) t.set_requires_grad(false);
    opt = std::make_unique<torch::optim::Adam>(
        q->parameters(), torch::optim::AdamOptions(p.learning_rate)
                             .betas({p.adam_beta1, p.adam_beta2})
                             .eps(p.adam_eps));
  }

  void copy_to_target(double tau) {
    torch::NoGradGuard no_grad;
    auto src = q->parameters();
    auto dst = target->parameters();
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (tau == 1.0) dst[i].copy_(src[i]);
      else dst[i].mul_(1.0 - tau).add_(src[i], tau);
    }
  }

  torch::Tensor loss(const ReplayBatch& b) const {
    const auto n = static_cast<std::int64_t>(b.size);
    const auto d = static_cast<std::int64_t>(b.obs_dim);
    if (b.obs_dim != obs_dim) throw InputError("DQN: batch obs_dim does not match the network");
    torch::Tensor target_q;
    {
      torch::NoGradGuard no_grad;
      torch::Tensor next_q = std::get<0>(target->forward(wrap(b.next_obs, n, d)).max(1));
      torch::Tensor r = torch::from_blob(const_cast<float*>(b.rewards.data()), {n}, torch::kFloat32);
      torch::Tensor done = torch::from_blob(const_cast<float*>(b.dones.data()), {n}, torch::kFloat32);
      target_q = r + (1.0 - done) * params.gamma * next_q;
    }
    torch::Tensor a = torch::from_blob(const_cast<std::int64_t*>(b.actions.data()), {n, 1}, torch::kInt64);
    torch::Tensor current = q->forward(wrap(b.obs, n, d)).gather(1, a).squeeze(1);
    return torch::nn::functional::smooth_l1_loss(current, target_q);
  }

  torch::Tensor forward(torch::nn::Sequential net, std::span<const float> obs) const {
    if (obs.size() != obs_dim) throw InputError("DQN: observation has the wrong size");
    torch::NoGradGuard no_grad;
    return net->forward(wrap(obs, 1, static_cast<std::int64_t>(obs_dim))).squeeze(0).contiguous();
  }
};

QLearner::QLearner(std::size_t obs_dim, int n_actions, const DqnParams& p, std::uint64_t init_seed)
    : impl_(std::make_unique<Impl>(obs_dim, n_actions, p, init_seed)) {}
QLearner::QLearner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
QLearner::~QLearner() = default;
QLearner::QLearner(QLearner&&) noexcept = default;
QLearner& QLearner::operator=(QLearner&&) noexcept = default;

std::size_t QLearner::obs_dim() const { return impl_->obs_dim; }
int QLearner::n_actions() const { return impl_->n_actions; }

static std::vector<float> to_vector(const torch::Tensor& t) {
  const float* d = t.data_ptr<float>();
  return {d, d + t.numel()};
}

std::vector<float> QLearner::q_values(std::span<const float> obs) const { return to_vector(impl_->forward(impl_->q, obs)); }
std::vector<float> QLearner::target_q_values(std::span<const float> obs) const {
  return to_vector(impl_->forward(impl_->target, obs));
}

int QLearner::greedy_action(std::span<const float> obs) const {
  const torch::Tensor qv = impl_->forward(impl_->q, obs);
  const float* d = qv.data_ptr<float>();
  int best = 0;
  for (int a = 1; a < impl_->n_actions; ++a)
    if (d[a] > d[best]) best = a;
  return best;
}

double QLearner::td_loss(const ReplayBatch& batch) const {
  torch::NoGradGuard no_grad;
  return impl_->loss(batch).item<double>();
}

double QLearner::train_step(const ReplayBatch& batch) {
  torch::Tensor loss = impl_->loss(batch);
  impl_->opt->zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(impl_->q->parameters(), impl_->params.max_grad_norm);
  impl_->opt->step();
  return loss.item<double>();
}

void QLearner::update_target() { impl_->copy_to_target(impl_->params.tau); }

namespace {

// FNV-1a (64 bit) over the raw bytes of every parameter of `net`, in registration order. Why: libtorch's reader
// does not check the archive's CRCs, so a model with flipped bytes inside a weight loaded and drove (review 30:
// every episode crashed, exit 0).
std::int64_t weights_checksum(const torch::nn::Sequential& net) {
  std::uint64_t h = kFnv1aBasis;
  for (const torch::Tensor& p : net->parameters()) {
    const torch::Tensor c = p.detach().to(torch::kCPU).contiguous();
    const auto* bytes = static_cast<const unsigned char*>(c.data_ptr());
    h = fnv1a({bytes, static_cast<std::size_t>(c.numel()) * c.element_size()}, h);
  }
  return static_cast<std::int64_t>(h);
}

// The loaded weights are the ones saved: the checksum matches (files written before it are checked for finite
// weights only) and every weight is finite.
void check_weights(torch::serialize::InputArchive& ar, const torch::nn::Sequential& net, const std::string& key,
                   const std::filesystem::path& path) {
  for (const torch::Tensor& p : net->parameters())
    if (!torch::isfinite(p).all().item<bool>())
      throw InputError(path.string() + ": the model has non-finite weights (a damaged file?)");
  c10::IValue stored;
  if (ar.try_read(key, stored) && (!stored.isInt() || stored.toInt() != weights_checksum(net)))
    throw InputError(path.string() + ": the weights do not match their checksum (a damaged file)");
}

// The "format" entry of every model and checkpoint file.
constexpr const char* kFormat = "lgl-dqn-1";
bool is_our_format(const c10::IValue& format) { return format.isString() && format.toStringRef() == kFormat; }

void write_header(torch::serialize::OutputArchive& ar, std::size_t obs_dim, int n_actions,
                  const std::vector<int>& arch) {
  ar.write("format", c10::IValue(std::string(kFormat)));
  ar.write("obs_dim", c10::IValue(static_cast<std::int64_t>(obs_dim)));
  ar.write("n_actions", c10::IValue(static_cast<std::int64_t>(n_actions)));
  std::vector<std::int64_t> a(arch.begin(), arch.end());
  ar.write("net_arch", torch::tensor(a, torch::kInt64));
}

std::int64_t read_int(torch::serialize::InputArchive& ar, const std::string& key) {
  c10::IValue v;
  ar.read(key, v);
  return v.toInt();
}

void atomic_save(torch::serialize::OutputArchive& ar, const std::filesystem::path& path) {
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw InputError(path.string() + ": cannot create its folder: " + ec.message());
  }
  std::ostringstream bytes;  // serialised in memory, then written whole by the one output helper
  try {
    ar.save_to(bytes);
  } catch (const c10::Error& e) {
    throw std::runtime_error(path.string() + ": cannot serialise the model: " + e.what_without_backtrace());
  }
  write_file_atomically(path.string(), bytes.view(), /*durable=*/true);
}

}  // namespace

void QLearner::save_model(const std::filesystem::path& path) const {
  torch::serialize::OutputArchive ar;
  write_header(ar, impl_->obs_dim, impl_->n_actions, impl_->params.net_arch);
  torch::serialize::OutputArchive net;
  impl_->q->save(net);
  ar.write("q_net", net);
  ar.write("q_net_checksum", c10::IValue(weights_checksum(impl_->q)));
  atomic_save(ar, path);
}

QLearner QLearner::load_model(const std::filesystem::path& path, const DqnParams& p) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": no such model file");
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path.string());
    c10::IValue format;
    ar.read("format", format);
    if (!is_our_format(format)) throw InputError(path.string() + ": not an lgl DQN model");
    const auto obs_dim = read_int(ar, "obs_dim");
    const auto n_actions = read_int(ar, "n_actions");
    torch::Tensor arch_t;
    ar.read("net_arch", arch_t);
    DqnParams q = p;
    q.net_arch.clear();
    for (std::int64_t i = 0; i < arch_t.numel(); ++i) q.net_arch.push_back(static_cast<int>(arch_t[i].item<std::int64_t>()));
    QLearner learner(static_cast<std::size_t>(obs_dim), static_cast<int>(n_actions), q, 0);
    torch::serialize::InputArchive net;
    ar.read("q_net", net);
    learner.impl_->q->load(net);
    check_weights(ar, learner.impl_->q, "q_net_checksum", path);
    learner.impl_->copy_to_target(1.0);
    return learner;
  } catch (const c10::Error& e) {
    throw InputError(path.string() + ": cannot read DQN model: " + e.what_without_backtrace());
  }
}

void QLearner::save_checkpoint(const std::filesystem::path& path, const TrainerState& s) const {
  torch::serialize::OutputArchive ar;
  write_header(ar, impl_->obs_dim, impl_->n_actions, impl_->params.net_arch);
  torch::serialize::OutputArchive net, target, opt;
  impl_->q->save(net);
  impl_->target->save(target);
  impl_->opt->save(opt);
  ar.write("q_net", net);
  ar.write("target_net", target);
  ar.write("optimizer", opt);
  ar.write("q_net_checksum", c10::IValue(weights_checksum(impl_->q)));
  ar.write("target_net_checksum", c10::IValue(weights_checksum(impl_->target)));
  ar.write("num_timesteps", c10::IValue(s.num_timesteps));
  ar.write("total_timesteps", c10::IValue(s.total_timesteps));
  ar.write("n_updates", c10::IValue(s.n_updates));
  ar.write("target_updates", c10::IValue(s.target_updates));
  ar.write("episodes", c10::IValue(s.episodes));
  ar.write("seed", c10::IValue(static_cast<std::int64_t>(s.seed)));
  ar.write("env", c10::IValue(s.env));
  ar.write("rng_state", c10::IValue(s.rng_state));
  ar.write("recent_rewards", torch::tensor(s.recent_rewards.empty() ? std::vector<double>{} : s.recent_rewards,
                                           torch::kFloat64));
  atomic_save(ar, path);
}

std::pair<QLearner, TrainerState> QLearner::read_checkpoint(const std::filesystem::path& path) const {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": no such checkpoint file");
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path.string());
    c10::IValue format;
    if (!ar.try_read("format", format) || !is_our_format(format))
      throw InputError(path.string() + ": not an lgl DQN checkpoint");
    if (read_int(ar, "obs_dim") != static_cast<std::int64_t>(impl_->obs_dim) ||
        read_int(ar, "n_actions") != impl_->n_actions)
      throw InputError(path.string() + ": checkpoint dimensions do not match the environment");
    torch::serialize::InputArchive net, target, opt;
    ar.read("q_net", net);
    ar.read("target_net", target);
    ar.read("optimizer", opt);
    // into a fresh learner, so that a file refused half-way changes nothing (the seed only draws the
    // initial weights, which the file's replace)
    auto fresh = std::make_unique<Impl>(impl_->obs_dim, impl_->n_actions, impl_->params, 0);
    fresh->q->load(net);
    fresh->target->load(target);
    check_weights(ar, fresh->q, "q_net_checksum", path);
    check_weights(ar, fresh->target, "target_net_checksum", path);
    fresh->opt->load(opt);
    TrainerState s;
    s.num_timesteps = read_int(ar, "num_timesteps");
    s.total_timesteps = read_int(ar, "total_timesteps");
    s.n_updates = read_int(ar, "n_updates");
    s.target_updates = read_int(ar, "target_updates");
    s.episodes = read_int(ar, "episodes");
    s.seed = static_cast<std::uint64_t>(read_int(ar, "seed"));
    if (c10::IValue env; ar.try_read("env", env) && env.isString()) s.env = env.toStringRef();  // "" before session 15
    c10::IValue rng;
    ar.read("rng_state", rng);
    s.rng_state = rng.toStringRef();
    torch::Tensor rr;
    ar.read("recent_rewards", rr);
    rr = rr.contiguous();
    const double* d = rr.data_ptr<double>();
    s.recent_rewards.assign(d, d + rr.numel());
    return {QLearner(std::move(fresh)), std::move(s)};
  } catch (const c10::Error& e) {
    throw InputError(path.string() + ": cannot read DQN checkpoint: " + e.what_without_backtrace());
  }
}

void set_torch_threads(int n) { torch::set_num_threads(n); }

}  // namespace lgl::agents::dqn
