// rimu-health-verdict: the system test's judge of rimud's HEALTH objects, for busybox sh
// steps in the QEMU guest (no jq there) and for the host's replay-agreement check.
//
//   rimu-health-verdict truth TRUTH.json HEALTH.json [--corrupt-expected]
//       each node's final state is the scenario truth's (tests/daemon/final_state_check.hpp,
//       the rule the host replay regression uses)
//   rimu-health-verdict same EXPECTED.json ACTUAL.json [--corrupt-expected]
//       the two HEALTH objects give every sensor the same state and isolate the same sensors
//   rimu-health-verdict before-silence WATCH.jsonl [--or-last]
//       prints the live run's final HEALTH: the last watched object before the trailing
//       run of objects with a stale sensor (the log ended, the nodes fell silent); with
//       --or-last, a file whose last object has no stale sensor gives that object (a
//       replay's output, which stops at the last frame)
//   rimu-health-verdict get FILE JSON_POINTER
//       prints one value of a JSON object (strings unquoted), e.g. /bus/state
//   rimu-health-verdict summary HEALTH.json
//       one line: states, isolated sensors, bus state
//
// Exit status: 0 agreed / printed, 1 disagreed (each difference on stdout), 2 bad usage or
// unreadable input (named on stderr). --corrupt-expected changes the expected side (node 1's
// state) so a check that must fail can be shown to (RIMUD_SYSTEM_CORRUPT_EXPECTED).

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/daemon/final_state_check.hpp"

namespace {

using nlohmann::json;

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be opened");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The file's JSON object; a JSON Lines file gives its last object (rimud --replay's final).
json read_object(const std::string& path) {
  const std::string text = read_text(path);
  std::istringstream lines(text);
  std::string line;
  std::string last;
  std::size_t line_number = 0;
  std::size_t last_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    last_number = line_number;
  }
  if (last.empty()) throw InputError(path + ": no JSON object in it");
  try {
    json j = json::parse(last);
    if (!j.is_object()) throw InputError(path + ":" + std::to_string(last_number) + ": not a JSON object");
    return j;
  } catch (const json::exception& e) {
    throw InputError(path + ":" + std::to_string(last_number) + ": " + e.what());
  }
}

std::vector<json> read_lines(const std::string& path) {
  const std::string text = read_text(path);
  std::istringstream lines(text);
  std::string line;
  std::vector<json> out;
  std::size_t line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      out.push_back(json::parse(line));
    } catch (const json::exception& e) {
      throw InputError(path + ":" + std::to_string(line_number) + ": " + e.what());
    }
  }
  return out;
}

const json& sensors_of(const json& health, const std::string& what) {
  if (health.value("class", "") != "HEALTH") throw InputError(what + ": not a HEALTH object");
  const json& s = health["sensors"];
  if (!s.is_array()) throw InputError(what + ": HEALTH without a sensors array");
  return s;
}

std::string isolated_of(const json& health) {
  std::string out;
  for (const json& s : health["sensors"]) {
    if (s.value("state", "") != "faulty") continue;
    if (!out.empty()) out += ',';
    out += std::to_string(s.value("id", 0));
  }
  return out.empty() ? "none" : out;
}

std::string summary_of(const json& health) {
  std::string states;
  for (const json& s : sensors_of(health, "HEALTH")) {
    if (!states.empty()) states += ',';
    states += s.value("state", "?");
  }
  const json& bus = health["bus"];
  return "epoch=" + std::to_string(health.value("epoch", 0)) + " states=" + states +
         " isolated=" + isolated_of(health) + " bus=" + (bus.is_object() ? bus.value("state", "?") : std::string("?"));
}

// The deliberate wrong expectation: sensor 1's state flipped between ok and faulty.
void corrupt_health(json& health) {
  json& s = health["sensors"][0];
  s["state"] = s.value("state", "") == "ok" ? "faulty" : "ok";
}

void corrupt_truth(json& truth) {
  for (json& node : truth["nodes"]) {
    if (node.value("node", 0) != 1) continue;
    json& e = node["expected"];
    e["state"] = e.value("state", "") == "ok" ? "faulty" : "ok";
    e["marginal"] = false;
  }
}

int report(const std::vector<std::string>& differences, const std::string& agreed) {
  if (differences.empty()) {
    std::cout << agreed << "\n";
    return 0;
  }
  for (const std::string& d : differences) std::cout << d << "\n";
  return 1;
}

int truth_verdict(const std::string& truth_path, const std::string& health_path, bool corrupt) {
  json truth;
  try {
    truth = json::parse(read_text(truth_path));
    (void)truth.at("nodes");
  } catch (const json::exception& e) {
    throw InputError(truth_path + ": not a rimu-sim truth file: " + e.what());
  }
  const json health = read_object(health_path);
  (void)sensors_of(health, health_path);
  if (corrupt) corrupt_truth(truth);
  try {
    return report(rimu::test::final_state_mismatches(truth, health), "as the truth: " + summary_of(health));
  } catch (const json::exception& e) {
    throw InputError(truth_path + ": truth without " + e.what());
  }
}

int same_verdict(const std::string& expected_path, const std::string& actual_path, bool corrupt) {
  json expected = read_object(expected_path);
  const json actual = read_object(actual_path);
  const json& want = sensors_of(expected, expected_path);
  const json& got = sensors_of(actual, actual_path);
  if (corrupt) corrupt_health(expected);
  std::vector<std::string> differences;
  if (want.size() != got.size()) {
    differences.push_back(std::to_string(got.size()) + " sensors, expected " + std::to_string(want.size()));
  } else {
    for (std::size_t i = 0; i < want.size(); ++i) {
      const std::string a = expected["sensors"][i].value("state", "?");
      const std::string b = got[i].value("state", "?");
      if (a != b) {
        differences.push_back("sensor " + std::to_string(i + 1) + " is " + b + " (" + got[i].value("reason", "?") +
                              "), expected " + a + " (" + expected["sensors"][i].value("reason", "?") + ")");
      }
    }
  }
  if (isolated_of(expected) != isolated_of(actual)) {
    differences.push_back("isolated " + isolated_of(actual) + ", expected " + isolated_of(expected));
  }
  return report(differences, "same health: " + summary_of(actual));
}

bool has_stale_sensor(const json& health) {
  for (const json& s : health["sensors"]) {
    if (s.value("state", "") == "stale") return true;
  }
  return false;
}

// Live, a log's end is silence: the epoch timer goes on and the nodes go stale one by one.
// The replay stops at the last frame instead. The live object comparable with the replay's
// final line is the last one before that trailing silence.
int before_silence(const std::string& watch_path, bool or_last) {
  const std::vector<json> objects = read_lines(watch_path);
  std::vector<const json*> healths;
  for (const json& o : objects) {
    if (o.is_object() && o.value("class", "") == "HEALTH" && o.value("epoch", 0) > 0) healths.push_back(&o);
  }
  std::size_t i = healths.size();
  while (i > 0 && has_stale_sensor(*healths[i - 1])) --i;
  if (i == 0) {
    std::cerr << watch_path << ": no HEALTH object without a stale sensor among " << healths.size() << "\n";
    return 1;
  }
  if (i == healths.size() && !or_last) {
    std::cerr << watch_path
              << ": the last HEALTH object has no stale sensor: the nodes never fell silent (log not over?)\n";
    return 1;
  }
  std::cout << healths[i - 1]->dump() << "\n";
  return 0;
}

int get_value(const std::string& path, const std::string& pointer) {
  const json j = read_object(path);
  try {
    const json& v = j.at(json::json_pointer(pointer));
    std::cout << (v.is_string() ? v.get<std::string>() : v.dump()) << "\n";
    return 0;
  } catch (const json::exception& e) {
    std::cerr << path << ": no " << pointer << " (" << e.what() << ")\n";
    return 1;
  }
}

int usage() {
  std::cerr << "usage: rimu-health-verdict truth TRUTH.json HEALTH.json [--corrupt-expected]\n"
               "       rimu-health-verdict same EXPECTED.json ACTUAL.json [--corrupt-expected]\n"
               "       rimu-health-verdict before-silence WATCH.jsonl [--or-last]\n"
               "       rimu-health-verdict get FILE JSON_POINTER\n"
               "       rimu-health-verdict summary HEALTH.json\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usage();
  const std::string& mode = args[0];
  const bool corrupt = args.size() == 4 && args[3] == "--corrupt-expected";
  try {
    if ((mode == "truth" || mode == "same") && (args.size() == 3 || corrupt)) {
      return mode == "truth" ? truth_verdict(args[1], args[2], corrupt) : same_verdict(args[1], args[2], corrupt);
    }
    if (mode == "before-silence" && (args.size() == 2 || (args.size() == 3 && args[2] == "--or-last"))) {
      return before_silence(args[1], args.size() == 3);
    }
    if (mode == "get" && args.size() == 3) return get_value(args[1], args[2]);
    if (mode == "summary" && args.size() == 2) {
      const json h = read_object(args[1]);
      (void)sensors_of(h, args[1]);
      std::cout << summary_of(h) << "\n";
      return 0;
    }
    return usage();
  } catch (const InputError& e) {
    std::cerr << "rimu-health-verdict: " << e.what() << "\n";
    return 2;
  } catch (const json::exception& e) {
    std::cerr << "rimu-health-verdict: " << mode << ": " << e.what() << "\n";
    return 2;
  }
}
