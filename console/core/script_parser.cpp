#include <cctype>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "console/core/script.hpp"

namespace fogbot::console {
namespace {

struct Token {
  std::string_view text;
  int column = 0;  // 1-based
};

/// Splits a line at whitespace; '#' starts a comment.
std::vector<Token> tokenize(std::string_view line) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size() || line[i] == '#') break;
    const std::size_t begin = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' &&
           line[i] != '#') {
      ++i;
    }
    tokens.push_back(Token{line.substr(begin, i - begin), static_cast<int>(begin) + 1});
  }
  return tokens;
}

std::optional<double> parse_number(std::string_view token) {
  double value = 0;
  const auto* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

/// Thrown inside the parser only, caught per line and turned into a ScriptError.
struct LineError {
  int column;
  std::string reason;
};

class LineParser {
 public:
  LineParser(std::vector<Token> tokens, int line_end_column, const ScriptLimits& limits)
      : tokens_(std::move(tokens)), end_column_(line_end_column), limits_(limits) {}

  Step parse() {
    Step step;
    const auto verb = next("a statement");
    if (verb.text == "drive") {
      parse_drive(step, false);
    } else if (verb.text == "height") {
      parse_drive(step, true);
    } else if (verb.text == "stop") {
      step.kind = StepKind::stop;
    } else if (verb.text == "estop") {
      step.kind = StepKind::estop;
    } else if (verb.text == "release") {
      step.kind = StepKind::release;
    } else if (verb.text == "arm") {
      const auto name = next("an arm action (grasp, release, clap, disco)");
      const auto action = arm_action_from_string(std::string(name.text));
      if (!action) {
        throw LineError{name.column, "unknown arm action '" + std::string(name.text) +
                                         "' (expected grasp, release, clap or disco)"};
      }
      step.kind = StepKind::arm;
      step.arm = *action;
    } else if (verb.text == "pickup") {
      const auto what = next("'start' or 'cancel'");
      if (what.text == "start") {
        step.kind = StepKind::pickup_start;
        if (has_more()) {
          const auto id = next("a tag id");
          const auto value = parse_number(id.text);
          if (!value || *value < 0 || *value > 586 || std::floor(*value) != *value) {
            throw LineError{id.column, "tag id must be an integer from 0 to 586 (tag36h11)"};
          }
          step.tag_id = static_cast<std::int32_t>(*value);
        }
      } else if (what.text == "cancel") {
        step.kind = StepKind::pickup_cancel;
      } else {
        throw LineError{what.column, "expected 'start' or 'cancel' after 'pickup'"};
      }
    } else if (verb.text == "wait") {
      if (peek_is("until")) {
        next("until");
        step.kind = StepKind::wait_until;
        step.condition = parse_condition();
        expect_word("within");
        step.duration_us = parse_duration("a timeout");
      } else {
        step.kind = StepKind::wait;
        step.duration_us = parse_duration("a duration");
      }
    } else if (verb.text == "expect") {
      step.condition = parse_condition();
      if (!has_more()) {
        step.kind = StepKind::expect_now;
      } else {
        const auto word = next("'within' or 'for'");
        if (word.text == "within") {
          step.kind = StepKind::expect_within;
        } else if (word.text == "for") {
          step.kind = StepKind::expect_for;
        } else {
          throw LineError{word.column, "expected 'within' or 'for' after the condition"};
        }
        step.duration_us = parse_duration("a duration");
      }
    } else {
      throw LineError{verb.column, "unknown statement '" + std::string(verb.text) + "'"};
    }
    if (has_more()) {
      throw LineError{tokens_[pos_].column,
                      "unexpected '" + std::string(tokens_[pos_].text) + "' at end of statement"};
    }
    return step;
  }

 private:
  bool has_more() const { return pos_ < tokens_.size(); }
  bool peek_is(std::string_view word) const {
    return has_more() && tokens_[pos_].text == word;
  }
  Token next(const std::string& what) {
    if (!has_more()) throw LineError{end_column_, "expected " + what};
    return tokens_[pos_++];
  }
  void expect_word(std::string_view word) {
    const auto token = next("'" + std::string(word) + "'");
    if (token.text != word) {
      throw LineError{token.column, "expected '" + std::string(word) + "', found '" +
                                        std::string(token.text) + "'"};
    }
  }
  double parse_bounded(const std::string& what, double limit) {
    const auto token = next(what);
    const auto value = parse_number(token.text);
    if (!value) throw LineError{token.column, "'" + std::string(token.text) + "' is not a number"};
    if (std::fabs(*value) > limit) {
      throw LineError{token.column, what + " " + std::string(token.text) + " exceeds the limit " +
                                        std::to_string(limit)};
    }
    return *value;
  }
  std::int64_t parse_duration(const std::string& what) {
    const auto token = next(what + " (e.g. 2s, 250ms)");
    const auto value = parse_duration_us(token.text);
    if (!value) {
      throw LineError{token.column, "'" + std::string(token.text) +
                                        "' is not a duration (use a number with ms, s or min)"};
    }
    if (*value > limits_.max_duration_us) {
      throw LineError{token.column, "duration exceeds the limit of one hour"};
    }
    return *value;
  }

  void parse_drive(Step& step, bool height_only) {
    if (height_only) {
      step.drive.height_rate_mps = parse_bounded("height rate (m/s)", limits_.max_height_rate_mps);
    } else {
      step.drive.linear_mps = parse_bounded("forward speed (m/s)", limits_.max_linear_mps);
      step.drive.yaw_rate_radps = parse_bounded("yaw rate (rad/s)", limits_.max_yaw_rate_radps);
      if (has_more() && parse_number(tokens_[pos_].text)) {
        step.drive.height_rate_mps =
            parse_bounded("height rate (m/s)", limits_.max_height_rate_mps);
      }
    }
    const auto word = next("'for' or 'until'");
    if (word.text == "for") {
      step.kind = StepKind::drive_for;
      step.duration_us = parse_duration("a duration");
    } else if (word.text == "until" && !height_only) {
      step.kind = StepKind::drive_until;
      step.condition = parse_condition();
      expect_word("within");
      step.duration_us = parse_duration("a timeout");
    } else {
      throw LineError{word.column, height_only ? "expected 'for' after the height rate"
                                               : "expected 'for' or 'until' after the set-point"};
    }
  }

  Condition parse_condition() {
    Condition condition;
    const std::size_t first = pos_;
    auto word = next("a condition");
    if (word.text == "not") {
      condition.negated = true;
      word = next("a condition after 'not'");
    }
    const auto threshold = [&](ConditionKind kind, const std::string& what) {
      condition.kind = kind;
      const auto token = next(what);
      const auto value = parse_number(token.text);
      if (!value) {
        throw LineError{token.column, "'" + std::string(token.text) + "' is not a number"};
      }
      condition.value = *value;
    };
    if (word.text == "pickup") {
      const auto what = next("done, succeeded, failed or running");
      if (what.text == "done") {
        condition.kind = ConditionKind::pickup_done;
      } else if (what.text == "succeeded") {
        condition.kind = ConditionKind::pickup_succeeded;
      } else if (what.text == "failed") {
        condition.kind = ConditionKind::pickup_failed;
      } else if (what.text == "running") {
        condition.kind = ConditionKind::pickup_running;
      } else {
        throw LineError{what.column, "expected done, succeeded, failed or running after 'pickup'"};
      }
    } else if (word.text == "estopped") {
      condition.kind = ConditionKind::estopped;
    } else if (word.text == "fell") {
      condition.kind = ConditionKind::fell;
    } else if (word.text == "grasped") {
      condition.kind = ConditionKind::grasped;
    } else if (word.text == "stopped") {
      condition.kind = ConditionKind::stopped;
    } else if (word.text == "link") {
      const auto what = next("'up'");
      if (what.text != "up") throw LineError{what.column, "expected 'up' after 'link'"};
      condition.kind = ConditionKind::link_up;
    } else if (word.text == "state") {
      const auto name = next("a state name");
      for (char c : name.text) {
        if (!(std::islower(static_cast<unsigned char>(c)) || c == '_' ||
              std::isdigit(static_cast<unsigned char>(c)))) {
          throw LineError{name.column, "a state name is lower-case letters, digits and '_'"};
        }
      }
      condition.kind = ConditionKind::state;
      condition.name = std::string(name.text);
    } else if (word.text == "speed" || word.text == "height") {
      const auto what = next("'above' or 'below'");
      const bool speed = word.text == "speed";
      if (what.text == "above") {
        threshold(speed ? ConditionKind::speed_above : ConditionKind::height_above, "a number");
      } else if (what.text == "below") {
        threshold(speed ? ConditionKind::speed_below : ConditionKind::height_below, "a number");
      } else {
        throw LineError{what.column, "expected 'above' or 'below'"};
      }
    } else {
      throw LineError{word.column, "unknown condition '" + std::string(word.text) +
                                       "' (pickup, estopped, fell, grasped, stopped, link, "
                                       "state, speed, height)"};
    }
    for (std::size_t i = first; i < pos_; ++i) {
      if (i > first) condition.text += ' ';
      condition.text += tokens_[i].text;
    }
    return condition;
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int end_column_;
  const ScriptLimits& limits_;
};

}  // namespace

std::string ScriptError::to_string() const {
  return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + reason;
}

void ScriptLimits::validate() const {
  if (max_steps == 0) throw std::invalid_argument("ScriptLimits: max_steps must be positive");
  if (max_line_bytes == 0) {
    throw std::invalid_argument("ScriptLimits: max_line_bytes must be positive");
  }
  if (!(max_linear_mps > 0) || !(max_yaw_rate_radps > 0) || !(max_height_rate_mps > 0)) {
    throw std::invalid_argument("ScriptLimits: set-point limits must be positive");
  }
  if (max_duration_us <= 0) {
    throw std::invalid_argument("ScriptLimits: max_duration_us must be positive");
  }
}

std::optional<std::int64_t> parse_duration_us(std::string_view token) {
  double scale = 0;
  std::string_view number;
  if (token.ends_with("ms")) {
    scale = 1e3;
    number = token.substr(0, token.size() - 2);
  } else if (token.ends_with("min")) {
    scale = 60e6;
    number = token.substr(0, token.size() - 3);
  } else if (token.ends_with("s")) {
    scale = 1e6;
    number = token.substr(0, token.size() - 1);
  } else {
    return std::nullopt;
  }
  const auto value = parse_number(number);
  if (!value || *value < 0 || *value * scale > 1e15) return std::nullopt;
  return static_cast<std::int64_t>(std::llround(*value * scale));
}

ParseResult parse_script(std::string_view text, const ScriptLimits& limits) {
  limits.validate();
  ParseResult result;
  Script script;
  int line_number = 0;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const auto line = text.substr(begin, end - begin);
    ++line_number;
    if (line.size() > limits.max_line_bytes) {
      result.errors.push_back(ScriptError{line_number, static_cast<int>(limits.max_line_bytes) + 1,
                                          "line longer than " +
                                              std::to_string(limits.max_line_bytes) + " bytes"});
    } else if (auto tokens = tokenize(line); !tokens.empty()) {
      std::string statement;
      for (const auto& token : tokens) {
        if (!statement.empty()) statement += ' ';
        statement += token.text;
      }
      const int end_column = static_cast<int>(line.size()) + 1;
      try {
        Step step = LineParser(std::move(tokens), end_column, limits).parse();
        step.line = line_number;
        step.text = std::move(statement);
        if (script.steps.size() >= limits.max_steps) {
          result.errors.push_back(ScriptError{line_number, 1,
                                              "more than " + std::to_string(limits.max_steps) +
                                                  " statements"});
          break;
        }
        script.steps.push_back(std::move(step));
      } catch (const LineError& error) {
        result.errors.push_back(ScriptError{line_number, error.column, error.reason});
      }
    }
    if (end == text.size()) break;
    begin = end + 1;
  }
  if (result.errors.empty()) result.script = std::move(script);
  return result;
}

}  // namespace fogbot::console
