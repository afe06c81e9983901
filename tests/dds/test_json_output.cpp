// The one JSON writer (tasc/json.hpp): `tasc run --json` (loop::summary_json) and `tasc
// monitor --json` (dds::state_json) agree on numbers that are not finite (null, both) and
// write valid JSON for any text (quotes, backslashes, control characters).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tasc/dds/json.hpp>
#include <tasc/json.hpp>
#include <tasc/loop/simulation.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(JsonOutput, NumbersThatAreNotFiniteAreNullAndTextIsEscaped) {
  tasc::json::Json o;
  o["nan"] = kNan;
  o["inf"] = kInf;
  o["minus_inf"] = -kInf;
  o["x"] = 1.5;
  o["text"] = std::string("a \"quoted\" back\\slash\nnew line\t\x01");
  const std::string line = tasc::json::line(o);
  EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  EXPECT_EQ(line.rfind("{\"nan\": null, \"inf\": null, \"minus_inf\": null, \"x\": 1.5, \"text\": ", 0), 0u)
      << line;
  const auto back = nlohmann::json::parse(line);
  EXPECT_TRUE(back["nan"].is_null());
  EXPECT_TRUE(back["inf"].is_null());
  EXPECT_TRUE(back["minus_inf"].is_null());
  EXPECT_EQ(back["x"].get<double>(), 1.5);
  EXPECT_EQ(back["text"].get<std::string>(), o["text"].get<std::string>());
}

TEST(JsonOutput, RunSummaryAndMonitorStateAgreeOnNan) {
  tasc::loop::RunResult r;
  r.task = "rosta";
  tasc::loop::OutputSummary out;
  out.name = "a.force_z";
  out.final = kNan;
  out.error = kNan;
  out.reference = kInf;
  r.outputs.push_back(out);
  r.notes.push_back("a note with \"quotes\"\nand a new line");
  const auto run = nlohmann::json::parse(tasc::loop::summary_json(r));
  EXPECT_TRUE(run["outputs"][0]["final"].is_null());
  EXPECT_TRUE(run["outputs"][0]["error"].is_null());
  EXPECT_TRUE(run["outputs"][0]["reference"].is_null());
  EXPECT_EQ(run["notes"][0].get<std::string>(), r.notes[0]);

  double y[3] = {kNan, 1.5, -kInf};
  tasc_msgs_msg_dds__State_ s{};
  s.t = kNan;
  s.y._length = s.y._maximum = 3;
  s.y._buffer = y;
  const std::string line = tasc::dds::state_json(s, 7);
  ASSERT_EQ(line.rfind("{\"state\"", 0), 0u) << line;  // what the monitor's readers look for
  const auto monitor = nlohmann::json::parse(line)["state"];
  EXPECT_TRUE(monitor["t"].is_null());
  EXPECT_TRUE(monitor["y"][0].is_null());
  EXPECT_EQ(monitor["y"][1].get<double>(), 1.5);
  EXPECT_TRUE(monitor["y"][2].is_null());
  EXPECT_EQ(monitor["take_ns"].get<long long>(), 7);
  // The same convention in both.
  EXPECT_EQ(run["outputs"][0]["final"], monitor["y"][0]);
}

TEST(JsonOutput, SetReplyIsOneJsonObject) {
  const auto j = nlohmann::json::parse(tasc::dds::reply_json(false, "gain \"x\": no such output", 0));
  EXPECT_FALSE(j["accepted"].get<bool>());
  EXPECT_EQ(j["reason"].get<std::string>(), "gain \"x\": no such output");
  EXPECT_EQ(j["applied_cycle"].get<long long>(), 0);
}

}  // namespace
