#include "sim/network/netem_cli.hpp"

#include <utility>  // before Asio: Boost 1.74 needs std::exchange declared

#include <boost/asio.hpp>

#include <csignal>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/cli_checks.hpp"
#include "sim/network/udp_proxy.hpp"

namespace fogbot::netsim {
namespace {

/// A validator from a parser that throws std::invalid_argument with the reason.
template <typename Parse>
CLI::Validator valid_if_parses(Parse parse, const std::string& name) {
  return CLI::Validator(
      [parse](const std::string& text) {
        try {
          parse(text);
          return std::string();
        } catch (const std::invalid_argument& error) {
          return std::string(error.what());
        }
      },
      "", name);
}

std::string preset_list() {
  std::string presets;
  for (auto name : preset_names()) {
    if (!presets.empty()) presets += ", ";
    presets += name;
  }
  return presets;
}

}  // namespace

NetemCommandLine::NetemCommandLine()
    : program_("fogbot-netem",
               "A UDP proxy that impairs traffic like Linux netem, without root.\n"
               "SIGINT or SIGTERM stop the proxy and write the report.") {
  auto& app = program_.app;
  const auto endpoint = valid_if_parses([](const std::string& text) { parse_endpoint(text); }, "HOST:PORT");
  const auto upstream = valid_if_parses(
      [](const std::string& text) {
        if (parse_endpoint(text).port() == 0) throw std::invalid_argument("the upstream port is 0");
      },
      "HOST:PORT");
  const auto profile = valid_if_parses([](const std::string& text) { parse_profile(text); }, "SPEC");
  app.add_option("--listen", options_.listen, "where clients send, HOST:PORT")->check(endpoint);
  app.add_option("--upstream", options_.upstream, "where datagrams go, HOST:PORT")->check(upstream);
  app.add_option("--profile", options_.forward_spec,
                 "client -> upstream impairment: " + preset_list() +
                     ", or key=value,... (delay, jitter, distribution, loss, loss_correlation, ge_p, ge_r, "
                     "ge_h, ge_k, duplicate, reorder, rate, queue), or a preset with overrides (lte,loss=5)")
      ->check(profile);
  app.add_option("--profile-back", options_.back_spec, "upstream -> client impairment (default: as --profile)")
      ->check(profile)
      ->default_str("");
  app.add_option("--seed", options_.seed, "seed of the impairment generators")->check(cli::not_negative());
  app.add_option("--max-pending", options_.max_pending, "datagrams queued per direction")
      ->check(cli::not_negative())
      ->check(CLI::Range(std::size_t{1}, std::size_t{10'000'000}));
  app.add_option("--report", report_path_, "JSON counters written at exit to FILE")->check(cli::writable_file());
}

std::optional<int> NetemCommandLine::parse(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (const auto status = program_.parse(argc, argv, out, err)) return status;
  finish();
  return std::nullopt;
}

std::optional<int> NetemCommandLine::parse(int argc, char** argv) {
  if (const auto status = program_.parse(argc, argv)) return status;
  finish();
  return std::nullopt;
}

void NetemCommandLine::finish() {
  // The specs have been checked: they parse.
  if (program_.app.count("--profile-back") == 0) options_.back_spec = options_.forward_spec;
  options_.forward = parse_profile(options_.forward_spec);
  options_.back = parse_profile(options_.back_spec);
  if (!report_path_.empty()) options_.report_path = report_path_;
}

int run_netem(const NetemOptions& options) {
  boost::asio::io_context io;
  ProxyConfig config;
  config.listen = parse_endpoint(options.listen);
  config.upstream = parse_endpoint(options.upstream);
  config.forward = options.forward;
  config.back = options.back;
  config.seed = options.seed;
  config.max_pending = options.max_pending;
  UdpProxy proxy(io, config);
  std::cerr << "fogbot-netem: listening on " << to_string(proxy.listen_endpoint()) << ", upstream "
            << options.upstream << ", forward " << options.forward_spec << ", back "
            << options.back_spec << ", seed " << options.seed << "\n";
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& error, int signal_number) {
    if (error) return;
    std::cerr << "fogbot-netem: signal " << signal_number << ", stopping\n";
    proxy.stop();
    io.stop();
  });
  io.run();
  std::string report = proxy.report_json();
  auto forward = proxy.stats(Direction::forward);
  auto back = proxy.stats(Direction::back);
  std::cerr << "fogbot-netem: forward received " << forward.received << " forwarded "
            << forward.forwarded << " lost " << forward.model.lost << "; back received "
            << back.received << " forwarded " << back.forwarded << " lost " << back.model.lost
            << "\n";
  if (options.report_path) {
    std::ofstream out(*options.report_path);
    out << report << "\n";
    out.close();
    if (!out) {
      std::cerr << "fogbot-netem: cannot write report " << *options.report_path << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace fogbot::netsim
