#pragma once
// Accounting of one trial: everything the network, the attacks and the processes left behind (proxy
// counters, budgets of what the harness sent, exits, memory samples, the programs' reports) gathered
// into its TrialResult, which evaluate() then judges (scenario/report.hpp).

#include <cstdint>
#include <string>

#include "scenario/attacks.hpp"
#include "scenario/report.hpp"
#include "scenario/scenario_kind.hpp"
#include "scenario/trial_network.hpp"
#include "scenario/trial_processes.hpp"
#include "sim/network/udp_proxy.hpp"

namespace fogbot::scenario {

/// An empty result naming the trial.
TrialResult new_trial_result(int index, uint64_t seed, Kind kind, const std::string& profile);

/// One proxy direction's counters as a hop of the report (every drop of the proxy's own as `dropped`).
HopCounters hop_counters(const netsim::DirectionStats& stats);

/// The hops' counters; what the impairment did that the receivers must reject (duplicates explain
/// "replay", late datagrams "too_old") added to their budgets; and everything the wrong-key console
/// sent as the server's wrong_key budget.
void account_network(TrialResult& trial, const TrialNetwork& network);

/// Adds a garbage burst to the garbage budgets of its targets.
void account_garbage(TrialResult& trial, const AttackCounts& sent);
/// Adds a replay to the replayed budgets of its targets.
void account_replay(TrialResult& trial, const AttackCounts& sent);

/// The process's record (exit, signals sent, crash, clean exit, memory trend) and its report read
/// into the trial; a report that is not JSON is a failure.
void account_process(TrialResult& trial, TrialProcess& process, const MemoryTrendConfig& memory);

/// Judges the trial (evaluate) by `criteria`, requiring a pickup in the pickup scenarios.
void judge(TrialResult& trial, Kind kind, Criteria criteria);

}  // namespace fogbot::scenario
