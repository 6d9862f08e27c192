// Cross-process bus tests on loopback for all four vendor pairs: the probe runs as two
// processes (pub and sub). Each test has its own DDS domain and topic, so ctest -j is safe.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pitsense/bus/bus.hpp"

namespace pitsense::bus {
namespace {

using namespace std::chrono_literals;

/// A child process with stdout+stderr in a file; killed if still running on destruction.
class Proc {
 public:
  Proc(const std::vector<std::string>& args, const std::string& log) : log_(log) {
    pid_ = fork();
    if (pid_ == 0) {
      FILE* f = std::fopen(log.c_str(), "w");
      if (f != nullptr) {
        dup2(fileno(f), 1);
        dup2(fileno(f), 2);
      }
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Proc() {
    if (pid_ > 0 && !done_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  std::string output() const {
    std::ifstream f(log_);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  bool wait_for_text(const std::string& text, std::chrono::milliseconds timeout) const {
    auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  /// Exit code, or -1 if it had to be killed after `timeout`.
  int wait(std::chrono::milliseconds timeout) {
    auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        done_ = true;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(20ms);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    done_ = true;
    return -1;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool done_ = false;
};

struct Pair {
  Vendor writer, reader;
};

class BusCrossProcess : public ::testing::TestWithParam<Pair> {
 protected:
  std::string name() const {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string n = std::string(info->name());
    for (char& c : n) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    return n;
  }
  std::string domain() const {
    return std::to_string(1 + std::hash<std::string>{}(name()) % 232);
  }
  std::vector<std::string> probe(const std::string& mode, Vendor v,
                                 std::vector<std::string> extra) const {
    std::vector<std::string> a = {std::string(PITSENSE_BIN_DIR) + "/pitsense-bus-probe", mode,
                                  "--dds", to_string(v), "--domain", domain(),
                                  "--topic", "/pitsense/test/" + name()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  std::string log(const std::string& side) const {
    return ::testing::TempDir() + "/bus_" + name() + "_" + side + ".log";
  }
  void run_pair(std::vector<std::string> extra, std::chrono::seconds timeout) {
    Proc sub(probe("sub", GetParam().reader, extra), log("sub"));
    ASSERT_TRUE(sub.wait_for_text("READY", 10s)) << sub.output();
    Proc pub(probe("pub", GetParam().writer, extra), log("pub"));
    int rs = sub.wait(timeout);
    int rp = pub.wait(10s);
    EXPECT_EQ(rs, 0) << "sub:\n" << sub.output() << "\npub:\n" << pub.output();
    EXPECT_NE(sub.output().find("OK "), std::string::npos) << sub.output();
    EXPECT_EQ(rp, 0) << pub.output();
  }
};

TEST_P(BusCrossProcess, ThousandSmallMessagesArriveIntactInOrder) {
  run_pair({"--kind", "small", "--count", "1000", "--timeout-s", "40"}, 45s);
}

TEST_P(BusCrossProcess, TenTwentyMegabyteCloudsArriveIntactInOrder) {
  run_pair({"--kind", "cloud", "--count", "10", "--bytes", "20000000", "--timeout-s", "80"}, 85s);
}

// A volatile stream of 2 MiB samples, 12 sessions in a row (each a new match): every sample
// arrives, from the first one written after the reader said it had matched. A Cyclone reader
// used to drop the first sample from a Fast DDS writer whenever the first heartbeat it
// processed covered that sample still in flight (common/bus/README.md, "Interop facts"); the
// bench then waited for it forever.
TEST_P(BusCrossProcess, FirstTwoMegabyteSamplesAfterEveryMatchArrive) {
  run_pair({"--kind", "bench", "--count", "3", "--bytes", "2097152", "--rounds", "12",
            "--timeout-s", "8"},
           25s);
}

TEST_P(BusCrossProcess, LateJoinerOfStateTopicGetsTheLastSample) {
  std::vector<std::string> extra = {"--kind", "state", "--count", "3", "--timeout-s", "20"};
  Proc pub(probe("pub", GetParam().writer, extra), log("pub"));
  ASSERT_TRUE(pub.wait_for_text("READY", 10s)) << pub.output();
  std::this_thread::sleep_for(200ms);  // the samples are written before the reader exists
  Proc sub(probe("sub", GetParam().reader, extra), log("sub"));
  int rs = sub.wait(25s);
  int rp = pub.wait(10s);
  EXPECT_EQ(rs, 0) << "sub:\n" << sub.output() << "\npub:\n" << pub.output();
  EXPECT_EQ(rp, 0) << pub.output();
}

INSTANTIATE_TEST_SUITE_P(
    Pairs, BusCrossProcess,
    ::testing::Values(Pair{Vendor::kCyclone, Vendor::kCyclone},
                      Pair{Vendor::kCyclone, Vendor::kFastDds},
                      Pair{Vendor::kFastDds, Vendor::kCyclone},
                      Pair{Vendor::kFastDds, Vendor::kFastDds}),
    [](const auto& info) {
      return to_string(info.param.writer) + "_to_" + to_string(info.param.reader);
    });

}  // namespace
}  // namespace pitsense::bus
