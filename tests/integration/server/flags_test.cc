// youbot-server's flags: defaults, values, --help and clear errors.
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "server/app/flags.h"

namespace youbot::server {
namespace {

const FlagDefaults kDefaults{"house.json", "web", "proto"};

TEST(Flags, DefaultsAndValues) {
  FlagResult r = ParseFlags({}, kDefaults);
  ASSERT_EQ(r.outcome, FlagResult::Outcome::kRun);
  EXPECT_EQ(r.config.scenario_path, "house.json");
  EXPECT_EQ(r.config.grpc_port, 50051);
  EXPECT_EQ(r.config.http_port, 8080);
  EXPECT_EQ(r.config.bind, "127.0.0.1");
  EXPECT_DOUBLE_EQ(r.config.speed, 1.0);
  r = ParseFlags({"--seed", "42", "--speed=0", "--grpc-port", "0", "--http-port=0", "--mode",
                  "none", "--token", "t", "--bind", "0.0.0.0"},
                 kDefaults);
  ASSERT_EQ(r.outcome, FlagResult::Outcome::kRun) << r.error;
  EXPECT_EQ(*r.config.seed, 42u);
  EXPECT_DOUBLE_EQ(r.config.speed, 0.0);
  EXPECT_EQ(r.config.grpc_port, 0);
  EXPECT_EQ(*r.config.mode, sim::LocalizationMode::kNone);
  EXPECT_EQ(r.config.token, "t");
  EXPECT_EQ(r.config.bind, "0.0.0.0");
  EXPECT_EQ(ParseFlags({"--help"}, kDefaults).outcome, FlagResult::Outcome::kHelp);
}

TEST(Flags, TokenFile) {
  const std::string path = ::testing::TempDir() + "/youbot_token_test";
  {
    std::ofstream out(path);
    out << "  from-file \n";
  }
  FlagResult r = ParseFlags({"--token-file", path}, kDefaults);
  ASSERT_EQ(r.outcome, FlagResult::Outcome::kRun) << r.error;
  EXPECT_EQ(r.config.token, "from-file");
  EXPECT_EQ(ParseFlags({"--token-file", path, "--token", "x"}, kDefaults).outcome,
            FlagResult::Outcome::kError);
  std::remove(path.c_str());
  EXPECT_EQ(ParseFlags({"--token-file", path}, kDefaults).outcome, FlagResult::Outcome::kError);
}

TEST(Flags, BadFlagsAreErrors) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"--bogus"}, {"--speed", "fast"}, {"--speed", "-1"},
                                             {"--grpc-port", "70000"}, {"--mode", "gps"},
                                             {"--seed", "x"}, {"--seed"}, {"--token", ""},
                                             {"--grpc-port", "9000", "--http-port", "9000"}}) {
    FlagResult r = ParseFlags(args, kDefaults);
    EXPECT_EQ(r.outcome, FlagResult::Outcome::kError) << args[0];
    EXPECT_FALSE(r.error.empty());
  }
}

}  // namespace
}  // namespace youbot::server
