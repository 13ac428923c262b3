#include "sim/network/netem_cli.hpp"

#include <utility>  // before Asio: Boost 1.74 needs std::exchange declared

#include <boost/asio.hpp>

#include <charconv>
#include <csignal>
#include <fstream>
#include <iostream>

#include "sim/network/udp_proxy.hpp"

namespace fogbot::netsim {
namespace {

uint64_t parse_unsigned(const std::string& flag, const std::string& text) {
  uint64_t value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw UsageError(flag + " needs a non-negative integer, got '" + text + "'");
  }
  return value;
}

}  // namespace

std::string netem_usage() {
  std::string presets;
  for (auto name : preset_names()) {
    if (!presets.empty()) presets += '|';
    presets += name;
  }
  return "usage: fogbot-netem [options]\n"
         "A UDP proxy that impairs traffic like Linux netem, without root.\n"
         "  --listen HOST:PORT       where clients send (default 127.0.0.1:47101)\n"
         "  --upstream HOST:PORT     where datagrams go (default 127.0.0.1:47100)\n"
         "  --profile SPEC           client -> upstream impairment: " + presets + "\n"
         "                           or key=value,... (delay, jitter, distribution, loss,\n"
         "                           loss_correlation, ge_p, ge_r, ge_h, ge_k, duplicate, reorder,\n"
         "                           rate, queue), or a preset with overrides (lte,loss=5)\n"
         "  --profile-back SPEC      upstream -> client impairment (default: as --profile)\n"
         "  --seed N                 seed of the impairment generators (default 1)\n"
         "  --max-pending N          datagrams queued per direction (default 20000)\n"
         "  --report FILE            JSON counters written at exit\n"
         "  --help                   this text\n"
         "SIGINT or SIGTERM stop the proxy and write the report.\n";
}

NetemOptions parse_netem_args(const std::vector<std::string>& args) {
  NetemOptions options;
  bool back_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--help" || flag == "-h") {
      options.help = true;
      continue;
    }
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw UsageError(flag + " needs a value");
      return args[++i];
    };
    try {
      if (flag == "--listen") {
        options.listen = value();
        parse_endpoint(options.listen);
      } else if (flag == "--upstream") {
        options.upstream = value();
        if (parse_endpoint(options.upstream).port() == 0) throw UsageError("--upstream port is 0");
      } else if (flag == "--profile") {
        options.forward_spec = value();
        options.forward = parse_profile(options.forward_spec);
      } else if (flag == "--profile-back") {
        options.back_spec = value();
        options.back = parse_profile(options.back_spec);
        back_given = true;
      } else if (flag == "--seed") {
        options.seed = parse_unsigned(flag, value());
      } else if (flag == "--max-pending") {
        options.max_pending = static_cast<std::size_t>(parse_unsigned(flag, value()));
        if (options.max_pending == 0 || options.max_pending > 10'000'000) {
          throw UsageError("--max-pending must be in 1..10000000");
        }
      } else if (flag == "--report") {
        options.report_path = value();
      } else {
        throw UsageError("unknown flag '" + flag + "' (see --help)");
      }
    } catch (const std::invalid_argument& error) {
      throw UsageError(flag + ": " + error.what());
    }
  }
  if (!back_given) {
    options.back = options.forward;
    options.back_spec = options.forward_spec;
  }
  return options;
}

int run_netem(const std::vector<std::string>& args) {
  NetemOptions options;
  try {
    options = parse_netem_args(args);
  } catch (const UsageError& error) {
    std::cerr << "fogbot-netem: " << error.what() << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << netem_usage();
    return 0;
  }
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
    if (!out) {
      std::cerr << "fogbot-netem: cannot write report " << *options.report_path << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace fogbot::netsim
