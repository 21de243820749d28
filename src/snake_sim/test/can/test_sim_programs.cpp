// The standalone programs: sim_can_bus and sim_motors as child processes, a host talking to them, clean exit.
#include <snake_can/rmd.h>
#include <snake_can/socketcand.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

using namespace snake_can;
namespace rmd = snake_can::rmd;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

namespace {

class Child {
 public:
  /** Starts @p args; with @p stderr_path its standard error goes to that file. */
  explicit Child(std::vector<std::string> args, const std::string& stderr_path = "") {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!stderr_path.empty())
      posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0; }
  /** The exit status once it ends by itself (-1 if it runs on for 5 s, or did not start). */
  int exitStatus() { return waitForExit(500); }
  /** SIGTERM, then the exit status (-1 if it had to be killed). */
  int terminate() {
    if (pid_ > 0) ::kill(pid_, SIGTERM);  // never kill(-1): that signals every process
    return waitForExit(200);
  }

 private:
  /** The exit status if the program ends within @p polls x 10 ms, else -1 (also when it was not running). */
  int waitForExit(int polls) {
    for (int i = 0; i < polls && pid_ > 0; ++i) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    return -1;
  }
  pid_t pid_ = -1;
};

/** A TCP port on 127.0.0.1 that was free a moment ago (the kernel picks it). */
int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  struct sockaddr_in a;
  std::memset(&a, 0, sizeof a);
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<struct sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<struct sockaddr*>(&a), &len) != 0)
    a.sin_port = 0;
  ::close(fd);
  return ntohs(a.sin_port);
}

/** Retries @p open until it succeeds (the child needs a moment to bind its socket). */
std::unique_ptr<CanBus> connect(const std::string& uri) {
  for (int i = 0; i < 200; ++i) {
    try {
      return openCanBus(uri);
    } catch (const CanError&) {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  return nullptr;
}

}  // namespace

TEST(SimPrograms, BusAndMotorsServeAHostOverSimAndSocketcand) {
  const std::string bin = SNAKE_SIM_BIN_DIR;
  const std::string socket = "@snake_sim_test_programs_" + std::to_string(::getpid());
  const int port = freePort();
  ASSERT_NE(port, 0);
  Child bus({bin + "/sim_can_bus", "--socket", socket, "--bitrate", "1000000", "--socketcand",
             "127.0.0.1:" + std::to_string(port)});
  ASSERT_TRUE(bus.running());
  auto host = connect("sim://" + socket);
  ASSERT_TRUE(host) << "sim_can_bus did not come up";
  Child motors({bin + "/sim_motors", "--config", SNAKE_SIM_MOTORS_YAML, "--bus", "sim://" + socket, "--silent", "7"});
  ASSERT_TRUE(motors.running());

  auto ask = [&](CanBus& b, int id) {
    const rmd::Request r = rmd::simpleRequest(id, rmd::Command::kReadStatus1);
    const auto deadline = Clock::now() + milliseconds(100);
    Frame f;
    b.write(rmd::encodeRequest(r));
    while (Clock::now() < deadline)
      if (b.read(f, deadline - Clock::now()) == CanStatus::kOk && rmd::decodeReplyTo(f, r)) return true;
    return false;
  };
  bool up = false;
  for (int i = 0; i < 100 && !up; ++i) up = ask(*host, 25);  // sim_motors joins when it has loaded its YAML
  ASSERT_TRUE(up) << "sim_motors does not answer";
  for (int id = 1; id <= 25; ++id) EXPECT_EQ(ask(*host, id), id != 7) << "motor " << id;

  auto tcp = connect("socketcand://127.0.0.1:" + std::to_string(port) + "/can0");
  ASSERT_TRUE(tcp) << "no socketcand endpoint on port " << port;
  EXPECT_TRUE(ask(*tcp, 3));

  EXPECT_EQ(motors.terminate(), 0);
  EXPECT_EQ(bus.terminate(), 0);
}

// A bad value of any flag stops the program with status 2 and a message naming the flag and the value (never a
// bare "stoi", never a silent default).
TEST(SimPrograms, EveryBadFlagIsRefusedByName) {
  const std::string bin = SNAKE_SIM_BIN_DIR;
  const std::string err = ::testing::TempDir() + "/sim_programs_stderr_" + std::to_string(::getpid());
  const std::string socket = "@snake_sim_test_flags_" + std::to_string(::getpid());
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{bin + "/sim_can_bus", "--socket", socket, "--socketcand", "127.0.0.1:abc"},
       "--socketcand: '127.0.0.1:abc': port 'abc' is not an integer in [0, 65535]"},
      {{bin + "/sim_can_bus", "--socket", socket, "--realtime-priority", "abc"},
       "--realtime-priority: 'abc' is not an integer"},
      {{bin + "/sim_can_bus", "--socket", socket, "--realtime-priority", "120"},
       "--realtime-priority: '120' is outside [0, 99]"},
      {{bin + "/sim_can_bus", "--socket", socket, "--bitrate", "1e6x"}, "--bitrate: '1e6x' is not a number"},
      {{bin + "/sim_can_bus", "--socket", socket, "--batch-window", "0.5"}, "--batch-window: '0.5' is outside"},
      {{bin + "/sim_can_bus", "--socket"}, "--socket: needs a value"},
      {{bin + "/sim_can_bus", "--sokcet", socket}, "--sokcet: unknown option"},
      {{bin + "/sim_motors", "--config", SNAKE_SIM_MOTORS_YAML, "--frame-loss", "lots"},
       "--frame-loss: 'lots' is not a number"},
      {{bin + "/sim_motors", "--config", SNAKE_SIM_MOTORS_YAML, "--silent", "3,x"},
       "--silent: '3,x' is not a comma-separated list of integers"},
      {{bin + "/sim_motors", "--config", SNAKE_SIM_MOTORS_YAML, "--seed", "-1"}, "--seed: '-1' is outside"},
      {{bin + "/sim_motors", "--config", SNAKE_SIM_MOTORS_YAML, "--realtime-priority", "abc"},
       "--realtime-priority: 'abc' is not an integer"},
      {{bin + "/sim_motors", "--config"}, "--config: needs a value"},
      {{bin + "/bench_can", "--seconds", "abc"}, "--seconds: 'abc' is not a number"},
      {{bin + "/bench_can", "--motors", "26"}, "--motors: '26' is outside [1, 25]"},
  };
  for (const Case& c : cases) {
    std::string line;
    for (const auto& a : c.args) line += a + " ";
    Child child(c.args, err);
    ASSERT_TRUE(child.running()) << line;
    EXPECT_EQ(child.exitStatus(), 2) << line;
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find(c.says), std::string::npos) << line << "\nsaid: " << text.str();
  }
  ::unlink(err.c_str());
}
