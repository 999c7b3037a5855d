// haze airlight's input limits: a line longer than 16 MiB is an error for that line (and is not
// kept in memory), later lines are still answered; orders above 1024 are refused.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> run(const std::string& input, int& status) {
  const std::string path = testing::TempDir() + "haze_airlight_limits_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                           std::to_string(getpid()) + ".jsonl";
  std::ofstream(path) << input;
  FILE* p = popen((std::string(HAZE_BINARY) + " airlight < " + path).c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int s = pclose(p);
  status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  std::remove(path.c_str());
  std::vector<std::string> lines;
  std::istringstream ss(out);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  return lines;
}

const char* good = R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0]},"medium":{"sigma_s":0.1}})j";

TEST(AirlightLimits, LongLine) {
  int status = 0;
  const auto lines = run(std::string((16u << 20) + 1, ' ') + "\n" + good + "\n", status);
  EXPECT_EQ(status, 1);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], R"j({"error":"<stdin>:1: error: expected a line of at most 16777216 bytes (16 MiB), got more"})j");
  EXPECT_EQ(lines[1].rfind(R"j({"L":)j", 0), 0u) << lines[1];
}

TEST(AirlightLimits, Order) {
  std::string c = "1";
  for (int i = 0; i < 1025; ++i) c += ",0";
  int status = 0;
  const auto lines = run(R"j({"eye":[0,0,0],"dir":[1,0,0],"light":{"position":[5,1,0],"distribution":{"legendre":[)j" +
                             c + R"j(]}},"medium":{"sigma_s":0.1}})j" "\n",
                         status);
  EXPECT_EQ(status, 1);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], R"j({"error":"<stdin>:1: error: light.distribution.legendre: expected at most 1025 coefficients (order 1024), got 1026"})j");
}

}  // namespace
