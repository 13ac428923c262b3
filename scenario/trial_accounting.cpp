#include "scenario/trial_accounting.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fogbot::scenario {
namespace {

using netsim::Direction;

// A hop's impairment, as what it may make its receiver reject.
void add_impairment(RejectBudget& receiver, const netsim::DirectionStats& hop) {
  receiver.duplicated += hop.model.duplicated;
  receiver.out_of_order += hop.model.out_of_order;
}

}  // namespace

TrialResult new_trial_result(int index, uint64_t seed, Kind kind, const std::string& profile) {
  TrialResult result;
  result.index = index;
  result.seed = seed;
  result.scenario = std::string(to_string(kind));
  result.profile = profile;
  return result;
}

HopCounters hop_counters(const netsim::DirectionStats& s) {
  HopCounters h;
  h.sent = s.received;
  h.delivered = s.forwarded;
  h.lost = s.model.lost;
  h.duplicated = s.model.duplicated;
  h.reordered = s.model.reordered;
  h.out_of_order = s.model.out_of_order;
  h.dropped = s.model.queue_drops + s.pending_drops + s.no_client_drops + s.send_errors + s.blackholed;
  h.injected = s.injected;
  return h;
}

void account_network(TrialResult& trial, const TrialNetwork& network) {
  for (auto [proxy, client] : {std::pair{&network.console_proxy(), "console"}, std::pair{&network.edge_proxy(), "edge"}}) {
    const auto forward = proxy->stats(Direction::forward);
    const auto back = proxy->stats(Direction::back);
    trial.hops[std::string(client) + "_to_server"] = hop_counters(forward);
    trial.hops["server_to_" + std::string(client)] = hop_counters(back);
    add_impairment(trial.budgets["server"], forward);
    add_impairment(trial.budgets[client], back);
  }
  // The fleet's edge hops to nodes 2 and 3 (node 1's is the edge hop above).
  for (std::size_t i = 1; i < kFleetNodes; ++i) {
    const netsim::UdpProxy* proxy = network.edge_node_proxy(i);
    if (!proxy) break;
    const std::string node = "node" + std::to_string(i + 1);
    trial.hops["edge_to_" + node] = hop_counters(proxy->stats(Direction::forward));
    trial.hops[node + "_to_edge"] = hop_counters(proxy->stats(Direction::back));
    add_impairment(trial.budgets["server"], proxy->stats(Direction::forward));
    add_impairment(trial.budgets["edge"], proxy->stats(Direction::back));
  }
  if (const auto* intruder = network.intruder_proxy()) {
    const auto forward = intruder->stats(Direction::forward);
    trial.hops["intruder_to_server"] = hop_counters(forward);
    trial.budgets["server"].wrong_key += forward.received;
  }
}

void account_garbage(TrialResult& trial, const AttackCounts& sent) {
  trial.budgets["server"].garbage += sent.at_server;
  trial.budgets["edge"].garbage += sent.at_edge;
  trial.budgets["console"].garbage += sent.at_console;
}

void account_replay(TrialResult& trial, const AttackCounts& sent) {
  trial.budgets["server"].replayed += sent.at_server;
  trial.budgets["edge"].replayed += sent.at_edge;
  trial.budgets["console"].replayed += sent.at_console;
}

void account_process(TrialResult& trial, TrialProcess& p, const MemoryTrendConfig& memory) {
  ProcessRecord record;
  record.name = p.process->name();
  record.pid = p.process->pid();
  record.exit = p.process->poll();
  record.sent_signals = p.process->sent_signals();
  record.crashed = record.exit && is_crash(*record.exit, record.sent_signals);
  // A console's exit status is its script's verdict (1: expectations failed), so for consoles only
  // an end by signal after our SIGTERM is unclean; server and edge must exit 0. nats-server ends
  // with status 1 after SIGTERM once it has shut down ("Server Exiting.."), so that is its clean end.
  const bool console_like = p.role == "console" || p.role == "intruder";
  const int clean_code = p.role == "nats" ? 1 : 0;
  record.unclean_exit = p.terminated_by_us && !p.sigkilled_by_us && record.exit && !record.crashed &&
                        (record.exit->signaled ||
                         (!console_like && record.exit->code != 0 && record.exit->code != clean_code));
  if (p.role == "console" && p.terminated_by_us && p.main_console) {
    trial.notes.push_back(record.name + " was stopped by the harness before its script ended");
  }
  record.report_path = p.report_path;
  record.report_expected = p.report_path.has_value() && !p.sigkilled_by_us && p.role != "intruder";
  MemoryTrendConfig warmup = memory;
  if (p.serving_from_age_s) warmup.warmup_s = std::max(warmup.warmup_s, *p.serving_from_age_s + memory.warmup_s);
  record.memory = analyze_memory(p.process->samples(), warmup);
  if (p.report_path && std::filesystem::exists(*p.report_path)) {
    record.report_found = true;
    try {
      std::ifstream in(*p.report_path);
      const nlohmann::json report = nlohmann::json::parse(in);
      if (p.role == "edge") {
        absorb_edge_report(trial, report, record.name);
        absorb_failover_report(trial, report);
      } else if (p.role == "console") {
        absorb_console_report(trial, report, record.name, p.main_console);
      } else if (p.role == "server") {
        absorb_rejections(trial, report, record.name);
      }
    } catch (const std::exception& error) {
      trial.failures.push_back(record.name + " report is not valid JSON: " + error.what());
    }
  }
  trial.processes.push_back(std::move(record));
}

void judge(TrialResult& trial, Kind kind, Criteria criteria) {
  criteria.require_pickup = kind == Kind::static_pickup || kind == Kind::turned_pickup ||
                            kind == Kind::anywhere_pickup || kind == Kind::carrier_pickup ||
                            (kind == Kind::failover && trial.failover && trial.failover->variant == "pickup");
  evaluate(trial, criteria);
}

}  // namespace fogbot::scenario
