#include "console/core/robot_listing.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace fogbot::console {

void ListQueryConfig::validate() const {
  if (nodes == 0) throw std::invalid_argument("list query: no relay node");
  if (answer_timeout_us <= 0) throw std::invalid_argument("list query: answer_timeout_us must be positive");
  if (resend_us <= 0) throw std::invalid_argument("list query: resend_us must be positive");
  if (max_restarts < 0) throw std::invalid_argument("list query: max_restarts must not be negative");
}

ListQuery::ListQuery(const ListQueryConfig& config, std::uint32_t first_request_id, std::int64_t now_us)
    : config_(config), request_id_(first_request_id), attempt_started_us_(now_us) {
  config_.validate();
}

void ListQuery::on_heard(std::int64_t now_us) {
  heard_ = true;
  last_heard_us_ = now_us;
}

void ListQuery::on_hello_result(bool accepted, const std::string& why, std::int64_t) {
  if (accepted) {
    accepted_ = true;
  } else if (!accepted_) {
    refused_ = why;
  }
}

void ListQuery::start_over(std::int64_t) {
  ++request_id_;
  total_.reset();
  rows_.clear();
  filled_.clear();
  last_request_us_.reset();  // ask at once
}

void ListQuery::on_page(const ListPage& page, std::int64_t now_us) {
  if (page.request_id != request_id_ || gave_up_) return;
  if (total_ && page.total != *total_) {
    // Robots came or went while we paged: the pages no longer fit together.
    if (restarts_ < config_.max_restarts) {
      ++restarts_;
      start_over(now_us);
      return;
    }
    total_.reset();  // out of start-overs: take the newest total, keep the rows that still fit
  }
  if (!total_) {
    total_ = page.total;
    rows_.resize(page.total);
    filled_.resize(page.total, false);
  }
  for (std::size_t i = 0; i < page.rows.size(); ++i) {
    const std::size_t at = std::size_t{page.first} + i;
    if (at >= rows_.size()) break;
    rows_[at] = page.rows[i];
    filled_[at] = true;
  }
  last_request_us_.reset();  // the next page at once
}

bool ListQuery::complete() const {
  return total_ && std::all_of(filled_.begin(), filled_.end(), [](bool f) { return f; });
}

void ListQuery::give_up(const std::string& why, ListStep& step, std::int64_t now_us) {
  failures_.push_back(NodeFailure{current_, why});
  if (tried_ == config_.nodes) {
    gave_up_ = true;
    step.gave_up = true;
    return;
  }
  ++tried_;
  current_ = (current_ + 1) % config_.nodes;
  attempt_started_us_ = now_us;
  heard_ = accepted_ = false;
  refused_.reset();
  start_over(now_us);
  step.move_to = current_;
}

ListStep ListQuery::tick(std::int64_t now_us) {
  ListStep step;
  if (gave_up_) {
    step.gave_up = true;
    return step;
  }
  if (complete()) {
    step.done = true;
    return step;
  }
  if (refused_) {
    give_up("refused (" + *refused_ + ")", step, now_us);
    return step;
  }
  const std::int64_t since_us = heard_ ? last_heard_us_ : attempt_started_us_;
  if (now_us - since_us > config_.answer_timeout_us) {
    give_up(heard_ ? "fell silent" : "no answer", step, now_us);
    return step;
  }
  if (accepted_ && (!last_request_us_ || now_us - *last_request_us_ >= config_.resend_us)) {
    last_request_us_ = now_us;
    const auto missing = std::find(filled_.begin(), filled_.end(), false);
    step.request = PageRequest{request_id_, static_cast<std::uint16_t>(missing - filled_.begin())};
  }
  return step;
}

std::string format_robot_table(const std::vector<RobotRow>& rows) {
  std::string table = "robot       node        state    rtt_ms  last heard\n";
  char line[160];
  for (const RobotRow& r : rows) {
    if (r.node_id == 0) {
      std::snprintf(line, sizeof line, "%-11u %-11s %-8s %6s  %s\n", r.robot_id, "-", r.state.c_str(), "-", "-");
    } else {
      std::snprintf(line, sizeof line, "%-11u %-11u %-8s %6.1f  %.2f s ago\n", r.robot_id, r.node_id, r.state.c_str(),
                    r.rtt_ms, r.heard_age_ms / 1000.0);
    }
    table += line;
  }
  return table;
}

}  // namespace fogbot::console
