#include "bench/stop_latency_sim.hpp"

#include <algorithm>
#include <queue>
#include <random>
#include <utility>

#include "sim/network/impairment.hpp"

namespace fogbot::bench {
namespace {

using edge::CommandUnit;
using edge::DriveCommand;
using edge::EdgeEvent;
using edge::TickOutput;

struct Packet {
  int64_t arrival_us;
  uint64_t order;  // tie-break: stable delivery order
  bool is_stop;
  DriveCommand command;
  bool operator>(const Packet& other) const {
    return arrival_us != other.arrival_us ? arrival_us > other.arrival_us : order > other.order;
  }
};

using Network = std::priority_queue<Packet, std::vector<Packet>, std::greater<>>;

// The sender and the network: packets go in at their send time and come out at their arrival.
// Delivers every packet due at or before now_us to the unit.
void deliver(Network& network, int64_t now_us, CommandUnit& unit) {
  while (!network.empty() && network.top().arrival_us <= now_us) {
    const Packet packet = network.top();
    network.pop();
    if (packet.is_stop) {
      unit.on_stop(packet.command.source, packet.command.seq, packet.arrival_us);
    } else {
      unit.on_drive(packet.command, packet.arrival_us);
    }
  }
}

class Link {
 public:
  Link(const RunSpec& spec) : spec_(spec), impairment_(netsim::parse_profile(spec.profile), spec.seed) {}

  // Sends one packet; returns its first copy's arrival (INT64_MAX when every copy was lost).
  int64_t send(int64_t now_us, bool is_stop, const DriveCommand& command, HoldFates* fates) {
    const auto fate = impairment_.on_send(now_us, spec_.packet_bytes);
    int64_t first = INT64_MAX;
    for (int i = 0; i < fate.copies; ++i) {
      const int64_t at = fate.deliver_us[static_cast<std::size_t>(i)];
      network_.push(Packet{at, order_++, is_stop, command});
      if (fates != nullptr) fates->arrivals.push_back(Arrival{command.seq, command.sent_us, at});
      first = std::min(first, at);
    }
    return first;
  }

  void deliver(int64_t now_us, CommandUnit& unit) { fogbot::bench::deliver(network_, now_us, unit); }

 private:
  const RunSpec& spec_;
  netsim::Impairment impairment_;
  Network network_;
  uint64_t order_ = 0;
};

DriveCommand drive_command(const RunSpec& spec, uint64_t seq, int64_t sent_us) {
  DriveCommand command;
  command.source = spec.source;
  command.seq = seq;
  command.sent_us = sent_us;
  command.linear_mps = 0.4F;
  command.deadman = true;
  command.ttl_ms = 500;
  return command;
}

bool is_window_expiry(const TickOutput& out, std::size_t i, edge::Source source) {
  return out.events[i].kind == EdgeEvent::window_expired && out.events[i].source == source;
}

// The hold's last arrival of any drive copy, and the arrival of its newest delivered seq (the last
// packet that could extend a window: an older copy arriving later may not).
struct LastArrivals {
  int64_t any = INT64_MIN;
  int64_t fresh = INT64_MIN;
};

LastArrivals last_arrivals(const HoldFates& fates) {
  LastArrivals last;
  uint64_t newest = 0;
  for (const Arrival& a : fates.arrivals) {
    last.any = std::max(last.any, a.arrival_us);
    if (a.seq > newest || (a.seq == newest && a.arrival_us < last.fresh)) {
      newest = a.seq;
      last.fresh = a.arrival_us;
    }
  }
  return last;
}

// After a release at ramp start and zero crossing (-1: not seen): the hold's measurements.
void record_hold(const RunSpec& spec, int64_t release, int64_t ramp_start, int64_t zero, int64_t first_stop_arrival,
                 const LastArrivals& last, RunResult& result) {
  if (ramp_start < 0 || zero < 0) return;
  ++result.holds_measured;
  result.ramp_start_ms.push_back(static_cast<double>(ramp_start - release) * 1e-3);
  result.zero_ms.push_back(static_cast<double>(zero - release) * 1e-3);
  if (spec.explicit_stop && first_stop_arrival != INT64_MAX && ramp_start >= first_stop_arrival) {
    result.edge_reaction_ms.push_back(static_cast<double>(ramp_start - first_stop_arrival) * 1e-3);
  }
  // Loss detection: only meaningful where no stop copy made it (the window had to notice).
  if ((!spec.explicit_stop || first_stop_arrival == INT64_MAX) && last.any != INT64_MIN) {
    result.detect_ms.push_back(static_cast<double>(ramp_start - last.any) * 1e-3);
    result.detect_fresh_ms.push_back(static_cast<double>(ramp_start - last.fresh) * 1e-3);
  }
}

// The edge's 200 Hz tick over a unit: what has arrived is delivered, then the unit ticks.
template <class Deliver>
struct Ticker {
  CommandUnit& unit;
  Deliver deliver;           // (now_us, unit): hands the unit what has arrived by now_us
  int64_t now = 0;           // the next tick's time
  float previous_linear = 0.0F;

  template <class OnTick>
  void until(int64_t until_us, OnTick&& on_tick) {
    for (; now <= until_us; now += kTickUs) {
      deliver(now, unit);
      const TickOutput out = unit.tick(now);
      on_tick(now, out);
      previous_linear = out.setpoint.linear_mps;
    }
  }
  // After a release: run until at rest (or 3 s); the ramp's start and the zero crossing (-1: not seen).
  std::pair<int64_t, int64_t> ramp_after(int64_t release_us) {
    int64_t ramp_start = -1;
    int64_t zero = -1;
    until(release_us + 3000000, [&](int64_t t, const TickOutput& out) {
      if (ramp_start < 0 && out.setpoint.linear_mps < previous_linear) ramp_start = t;
      if (zero < 0 && out.setpoint.linear_mps == 0.0F) zero = t;
    });
    return {ramp_start, zero};
  }
};
template <class Deliver>
Ticker(CommandUnit&, Deliver) -> Ticker<Deliver>;

}  // namespace

RunResult run(const RunSpec& spec) {
  CommandUnit unit(spec.edge);
  Link link(spec);
  std::mt19937_64 rng(spec.seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> hold_s(spec.hold_min_s, spec.hold_max_s);
  std::uniform_real_distribution<double> idle_s(0.5, 1.5);
  std::uniform_int_distribution<int64_t> send_jitter(-spec.sender_jitter_us, spec.sender_jitter_us);
  uint64_t seq = 0;
  RunResult result;

  Ticker ticker{unit, [&link](int64_t t, CommandUnit& u) { link.deliver(t, u); }};

  // Start with the sender offset from the tick grid, as a real console would be.
  int64_t clock = 1234;
  for (int h = 0; h < spec.holds; ++h) {
    clock += static_cast<int64_t>(idle_s(rng) * 1e6);
    const int64_t hold_start = clock;
    const int64_t hold_us = static_cast<int64_t>(hold_s(rng) * 1e6);
    const int64_t release = hold_start + hold_us;
    int64_t first_drive_arrival = INT64_MAX;
    HoldFates fates;
    fates.start_us = hold_start;
    fates.release_us = release;
    // A window expiring after the hold's first arrival and before the release is a false stop.
    auto count_false_stops = [&](int64_t t, const TickOutput& out) {
      for (std::size_t i = 0; i < out.event_count; ++i) {
        if (is_window_expiry(out, i, spec.source) && out.events[i].at_us >= first_drive_arrival && t < release) {
          ++result.false_stops;
          result.false_stop_at_s.push_back(result.held_s + static_cast<double>(t - hold_start) * 1e-6);
        }
      }
    };
    // Sends interleaved with ticks in time order.
    for (int64_t nominal = hold_start; nominal < release; nominal += spec.period_us) {
      const int64_t sent = std::max(clock, nominal + send_jitter(rng));
      clock = sent;
      ticker.until(sent - 1, count_false_stops);
      const int64_t arrival = link.send(sent, false, drive_command(spec, ++seq, sent), &fates);
      first_drive_arrival = std::min(first_drive_arrival, arrival);
    }
    clock = release;
    int64_t first_stop_arrival = INT64_MAX;
    ticker.until(release - 1, count_false_stops);
    if (spec.explicit_stop) {
      ++seq;
      for (int copy = 0; copy < 3; ++copy) {
        DriveCommand stop;
        stop.source = spec.source;
        stop.seq = seq;
        stop.sent_us = release;
        first_stop_arrival = std::min(first_stop_arrival, link.send(release, true, stop, nullptr));
      }
      if (first_stop_arrival == INT64_MAX) ++result.all_stop_copies_lost;
    }
    const LastArrivals last = last_arrivals(fates);
    result.held_s += static_cast<double>(hold_us) * 1e-6;
    const auto [ramp_start, zero] = ticker.ramp_after(release);
    clock = std::max(clock, ticker.now);
    record_hold(spec, release, ramp_start, zero, first_stop_arrival, last, result);
    if (!spec.explicit_stop) {
      std::stable_sort(fates.arrivals.begin(), fates.arrivals.end(),
                       [](const Arrival& a, const Arrival& b) { return a.arrival_us < b.arrival_us; });
      result.fates.push_back(std::move(fates));
    }
  }
  result.status = unit.source_status(spec.source);
  return result;
}

RunResult replay(const RunSpec& spec, const std::vector<HoldFates>& fates) {
  CommandUnit unit(spec.edge);
  Network network;
  uint64_t order = 0;
  RunResult result;
  Ticker ticker{unit, [&network](int64_t t, CommandUnit& u) { deliver(network, t, u); }};  // on run()'s grid
  for (const HoldFates& hold : fates) {
    // Every copy of the hold enters the network at once: none is delivered before its arrival, and
    // equal arrivals keep their recorded order (run()'s send order), so the unit sees what it saw.
    int64_t first_drive_arrival = INT64_MAX;
    for (const Arrival& a : hold.arrivals) {
      DriveCommand command = drive_command(spec, a.seq, a.sent_us);
      network.push(Packet{a.arrival_us, order++, false, command});
      first_drive_arrival = std::min(first_drive_arrival, a.arrival_us);
    }
    ticker.until(hold.release_us - 1, [&](int64_t t, const TickOutput& out) {
      for (std::size_t i = 0; i < out.event_count; ++i) {
        if (is_window_expiry(out, i, spec.source) && out.events[i].at_us >= first_drive_arrival && t >= hold.start_us) {
          ++result.false_stops;
          result.false_stop_at_s.push_back(result.held_s + static_cast<double>(t - hold.start_us) * 1e-6);
        }
      }
    });
    result.held_s += static_cast<double>(hold.release_us - hold.start_us) * 1e-6;
    const auto [ramp_start, zero] = ticker.ramp_after(hold.release_us);
    record_hold(spec, hold.release_us, ramp_start, zero, INT64_MAX, last_arrivals(hold), result);
    result.fates.push_back(hold);
  }
  result.status = unit.source_status(spec.source);
  return result;
}

ColdStart cold_start(const RunSpec& spec, double drive_s) {
  CommandUnit unit(spec.edge);
  Link link(spec);
  ColdStart result;
  const int64_t start = 1234;
  const int64_t end = start + static_cast<int64_t>(drive_s * 1e6);
  int64_t now = 0;
  uint64_t seq = 0;
  uint64_t received = 0;
  bool on = false;
  for (int64_t sent = start; sent < end; sent += spec.period_us) {
    for (; now < sent; now += kTickUs) {
      link.deliver(now, unit);
      const TickOutput out = unit.tick(now);
      for (std::size_t i = 0; i < out.event_count; ++i) {
        if (is_window_expiry(out, i, spec.source) && on) {
          result.false_stop_at_s.push_back(static_cast<double>(now - start) * 1e-6);
        }
      }
      const edge::SourceStatus status = unit.source_status(spec.source);
      on = on || status.on;
      if (status.received != received) {
        received = status.received;
        result.at_s.push_back(static_cast<double>(now - start) * 1e-6);
        result.window_ms.push_back(static_cast<double>(status.window_us) * 1e-3);
      }
    }
    link.send(sent, false, drive_command(spec, ++seq, sent), nullptr);
  }
  return result;
}

}  // namespace fogbot::bench
