// A fuzz driver for every decoder of untrusted input, built with AddressSanitizer and
// UndefinedBehaviorSanitizer (tests/fuzz/CMakeLists.txt): the JSON entry points (plan request,
// predict request, training configuration, model file, planner and service configuration,
// episode-log lines) and the CDR decoder of the DDS plan request.
//
//   decoder_fuzz CORPUS_DIR MUTATIONS [SEED]
//   decoder_fuzz --encode-cdr PLAN.json OUT.bin   (makes a cdr_ seed from a plan request)
//
// Each corpus file's name says its decoder (plan_*.json, predict_*, train_*, model_*, planner_*,
// service_*, log_*, cdr_*). The driver decodes every file as it is, then mutated copies
// (deterministic in SEED: byte flips, insertions of JSON tokens, deletions, duplications,
// splices), MUTATIONS of them: a count, not a time, so that a run does the same work (the same
// inputs, for the same SEED) however loaded the machine is. An input may be refused, but only
// with the decoder's own error carrying a message (and a field where the decoder names one);
// anything else (another exception, a crash, a sanitizer report) ends the run with status 1 and
// the input in decoder_fuzz-failure.bin for a replay. A run in which some decoder of the corpus
// got no mutated input at all fails too (status 1): it would pass without testing that decoder.
// No libFuzzer: the project compiler is GCC.
#include <Eigen/Dense>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include <sanitizer/common_interface_defs.h>

#include "core/planner/request_validation.h"
#include "idl/drcmpcPubSubTypes.h"
#include "io/episode_log.h"
#include "io/json_read.h"
#include "io/model_json.h"
#include "io/model_store.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "io/wire_json.h"
#include "service/api_error.h"
#include "service/json_limits.h"
#include "service/predict_request.h"
#include "service/service_config.h"
#include "trainer/train_config.h"
#include "wire/checked_dds_type.h"
#include "wire/dds_convert.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The input being decoded: a sanitizer report writes it out before the process ends.
const std::string* g_current = nullptr;

void writeCurrentInput() {
  if (!g_current) return;
  std::ofstream("decoder_fuzz-failure.bin", std::ios::binary) << *g_current;
  std::fprintf(stderr, "decoder_fuzz: the input is in decoder_fuzz-failure.bin\n");
}

// A refusal is fine when it explains itself.
void checkFieldError(const drcmpc::FieldError& e) {
  // A field named by the input may hold a NUL ("plann\u0000er"), which ends what() early.
  // An unknown empty key ("": 1) is named by an empty field; its message still says what.
  const bool has_nul = e.field().find('\0') != std::string::npos;
  if (!has_nul && std::strlen(e.what()) <= e.field().size() + 2)
    throw std::logic_error(std::string("a FieldError without field or message: ") + e.what());
}

json bodyOf(const std::string& bytes) { return drcmpc::service::parseBodyObject(bytes, 32); }

void decodePlan(const std::string& bytes) {
  const drcmpc::PlanRequest r = drcmpc::planRequestFromJson(bodyOf(bytes));
  drcmpc::validateRequest(r, drcmpc::PlannerConfig{});
}

void decodePredict(const std::string& bytes) {
  const auto p = drcmpc::service::predictRequestFromJson(bodyOf(bytes));
  drcmpc::service::validatePredictRequest(p, drcmpc::PlannerConfig{});
}

std::string g_config_dir;  // the repository's config/ (scenario files of training configs)

void decodeTrain(const std::string& bytes) {
  drcmpc::trainConfigFromJson(drcmpc::json_read::parseStrict(bytes), g_config_dir + "/train");
}

void decodeModel(const std::string& bytes) {
  drcmpc::modelFromJson(drcmpc::json_read::parseStrict(bytes));
}

void decodePlanner(const std::string& bytes) {
  drcmpc::plannerConfigFromJson(drcmpc::json_read::parseStrict(bytes));
}

void decodeService(const std::string& bytes) {
  drcmpc::service::serviceConfigFromJson(drcmpc::json_read::parseStrict(bytes), g_config_dir);
}

void decodeLog(const std::string& bytes) {
  const drcmpc::JsonLines lines = drcmpc::parseJsonLines(bytes, "fuzz");
  drcmpc::trajectoriesFromRecords(lines.records);
}

void decodeCdr(const std::string& bytes) {
  // The type support the service registers (wire/dds_participant.cpp).
  drcmpc::dds::CheckedType<drcmpc_msgs::msg::dds_::PlanRequest_PubSubType> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  drcmpc::msg::PlanRequestMsg m;
  if (!type.deserialize(&payload, &m)) return;  // refused by Fast CDR: too short
  const drcmpc::WireRequest w = drcmpc::dds::fromMsg(m);
  drcmpc::validateRequest(w.request, drcmpc::PlannerConfig{});
}

const std::map<std::string, std::function<void(const std::string&)>> kDecoders = {
    {"plan", decodePlan},   {"predict", decodePredict}, {"train", decodeTrain},
    {"model", decodeModel}, {"planner", decodePlanner}, {"service", decodeService},
    {"log", decodeLog},     {"cdr", decodeCdr}};

// Runs one decoder; returns false (and says why) when it failed otherwise than by refusing.
bool decodeOnce(const std::string& kind, const std::string& bytes) {
  try {
    kDecoders.at(kind)(bytes);
  } catch (const drcmpc::FieldError& e) {
    try {
      checkFieldError(e);
    } catch (const std::exception& bad) {
      std::fprintf(stderr, "decoder_fuzz: %s: %s\n", kind.c_str(), bad.what());
      return false;
    }
  } catch (const drcmpc::service::ApiError& e) {
    if (std::strlen(e.what()) == 0 || e.status() < 400 || e.status() > 499) {
      std::fprintf(stderr, "decoder_fuzz: %s: ApiError %d without message\n", kind.c_str(),
                   e.status());
      return false;
    }
  } catch (const json::parse_error&) {   // syntax: its message names the byte
  } catch (const drcmpc::StoreError&) {  // a model reference ("name@version")
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decoder_fuzz: %s: unexpected %s: %s\n", kind.c_str(), typeid(e).name(),
                 e.what());
    return false;
  }
  return true;
}

// xorshift64*: the same mutations for the same seed on every machine.
struct Random {
  std::uint64_t s;
  std::uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
};

const char* kTokens[] = {"{",
                         "}",
                         "[",
                         "]",
                         "\"",
                         ",",
                         ":",
                         "null",
                         "true",
                         "-1",
                         "0",
                         "1e308",
                         "-1e308",
                         "1e999",
                         "\"px\"",
                         "\"id\"",
                         "\"\"",
                         "\"model\"",
                         "1.5",
                         "[[",
                         "{\"a\":",
                         "\\u0000",
                         "9007199254740993",
                         "\"planner\":\"nmpc\","};

std::string mutate(const std::string& in, const std::vector<std::string>& all, Random& rng) {
  std::string s = in;
  const int rounds = 1 + static_cast<int>(rng.below(4));
  for (int r = 0; r < rounds; ++r) {
    switch (rng.below(6)) {
      case 0:  // flip a byte
        if (!s.empty()) s[rng.below(s.size())] ^= static_cast<char>(1 + rng.below(255));
        break;
      case 1: {  // insert a token
        const char* t = kTokens[rng.below(std::size(kTokens))];
        s.insert(rng.below(s.size() + 1), t);
        break;
      }
      case 2:  // delete a range
        if (!s.empty()) {
          const std::size_t at = rng.below(s.size());
          s.erase(at, 1 + rng.below(std::min<std::size_t>(16, s.size() - at)));
        }
        break;
      case 3:  // duplicate a range
        if (!s.empty() && s.size() < 100000) {
          const std::size_t at = rng.below(s.size());
          const std::size_t n = 1 + rng.below(std::min<std::size_t>(64, s.size() - at));
          s.insert(rng.below(s.size() + 1), s.substr(at, n));
        }
        break;
      case 4: {  // splice with another input
        const std::string& other = all[rng.below(all.size())];
        if (!other.empty()) {
          const std::size_t from = rng.below(other.size());
          s = s.substr(0, rng.below(s.size() + 1)) + other.substr(from);
        }
        break;
      }
      default:  // a random byte
        s.insert(rng.below(s.size() + 1), 1, static_cast<char>(rng.below(256)));
    }
  }
  return s;
}

}  // namespace

// The CDR bytes a DDS client sends for the plan request in a JSON file.
int encodeCdr(const std::string& json_path, const std::string& out_path) {
  std::ifstream in(json_path);
  std::stringstream ss;
  ss << in.rdbuf();
  const drcmpc::WireRequest w =
      drcmpc::wireRequestFromJson(drcmpc::json_read::parseStrict(ss.str()));
  drcmpc::msg::PlanRequestMsg m = drcmpc::dds::toMsg(w.request, "fuzz-client", w.model);
  drcmpc_msgs::msg::dds_::PlanRequest_PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return 1;
  std::ofstream(out_path, std::ios::binary)
      .write(reinterpret_cast<const char*>(payload.data), payload.length);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--encode-cdr") return encodeCdr(argv[2], argv[3]);
  if (argc < 3) {
    std::fprintf(stderr, "usage: decoder_fuzz CORPUS_DIR MUTATIONS [SEED]\n");
    return 2;
  }
  const fs::path corpus = argv[1];
  char* end = nullptr;
  const unsigned long long mutations = std::strtoull(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || argv[2][0] == '-' || mutations == 0) {
    std::fprintf(stderr, "decoder_fuzz: MUTATIONS must be a whole number >= 1, not '%s'\n",
                 argv[2]);
    return 2;
  }
  Random rng{argc > 3 ? std::strtoull(argv[3], nullptr, 10) | 1 : 0x9e3779b97f4a7c15ull};
  g_config_dir = (corpus / "../../../config").lexically_normal().string();

  std::vector<std::pair<std::string, std::string>> inputs;  // kind, bytes
  std::vector<std::string> all;
  for (const auto& e : fs::directory_iterator(corpus)) {
    const std::string name = e.path().filename().string();
    const std::string kind = name.substr(0, name.find('_'));
    if (!kDecoders.count(kind)) {
      std::fprintf(stderr, "decoder_fuzz: %s: no decoder '%s'\n", name.c_str(), kind.c_str());
      return 2;
    }
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    inputs.emplace_back(kind, ss.str());
    all.push_back(ss.str());
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "decoder_fuzz: no corpus in %s\n", corpus.c_str());
    return 2;
  }
  __sanitizer_set_death_callback(writeCurrentInput);
  auto fail = [](const std::string& kind, const std::string& bytes) {
    std::ofstream("decoder_fuzz-failure.bin", std::ios::binary) << bytes;
    std::fprintf(stderr, "decoder_fuzz: %s input written to decoder_fuzz-failure.bin\n",
                 kind.c_str());
    return 1;
  };
  for (const auto& [kind, bytes] : inputs) {
    g_current = &bytes;
    if (!decodeOnce(kind, bytes)) return fail(kind, bytes);
  }

  std::size_t runs = 0;
  std::map<std::string, std::size_t> per_kind;
  for (const auto& [kind, bytes] : inputs) per_kind[kind] = 0;
  while (runs < mutations) {
    const auto& [kind, bytes] = inputs[rng.below(inputs.size())];
    const std::string input = mutate(bytes, all, rng);
    g_current = &input;  // for a sanitizer report, which ends the process
    if (!decodeOnce(kind, input)) return fail(kind, input);
    ++runs;
    ++per_kind[kind];
  }
  std::printf("decoder_fuzz: %zu corpus inputs, %zu mutated inputs (", inputs.size(), runs);
  for (const auto& [kind, n] : per_kind) std::printf(" %s %zu", kind.c_str(), n);
  std::printf(" )\n");
  for (const auto& [kind, n] : per_kind)
    if (n == 0) {
      std::fprintf(stderr, "decoder_fuzz: no mutated input for decoder '%s': raise MUTATIONS\n",
                   kind.c_str());
      return 1;
    }
  std::printf("decoder_fuzz: no failure\n");
  return 0;
}
