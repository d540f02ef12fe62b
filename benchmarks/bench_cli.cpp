// The headless binary as a batch user runs it (whole processes, output to /dev/null): start-up, 1,000 validity
// checks in one `validate --poses` call, one `validate` process per pose, and `serve` answering 1,000
// validate / robustness / plan requests from a file, against `serve` answering one ping (its start-up).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

namespace {

const std::string kSource = POISE_SOURCE_DIR;
const std::string kPoise = POISE_BINARY;
const double kCubeZ = 2.3 + std::cbrt(2.0) / 2;

// 1,000 seeded cube poses on the Table's top (yaw only), as pose arrays and as serve requests
struct Files {
  std::string poses = "/tmp/poise-bench-poses.jsonl", validate = "/tmp/poise-bench-validate.jsonl",
              robustness = "/tmp/poise-bench-robustness.jsonl", plan = "/tmp/poise-bench-plan.jsonl",
              ping = "/tmp/poise-bench-ping.jsonl", sample = "/tmp/poise-bench-sample.jsonl";
  Files() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> x(-1.5, 1.5), y(-0.8, 0.8), yaw(-M_PI, M_PI);
    std::ofstream p(poses), v(validate), r(robustness), pl(plan), pi(ping), sa(sample);
    const std::string scene = "\"scene\": \"" + kSource + "/scenes/table.json\"";
    const std::string object = "\"object\": \"" + kSource + "/scenes/objects/cube.json\"";
    for (int i = 0; i < 1000; ++i) {
      const double a = yaw(rng) / 2;
      char pose[200];
      std::snprintf(pose, sizeof pose, "[%.9f, %.9f, %.17g, 0, 0, %.17g, %.17g]", x(rng), y(rng), kCubeZ, std::sin(a),
                    std::cos(a));
      p << pose << "\n";
      v << "{\"id\": " << i << ", \"command\": \"validate\", " << scene << ", " << object << ", \"pose\": " << pose
        << "}\n";
      r << "{\"id\": " << i << ", \"command\": \"robustness\", \"scene\": \"" << kSource
        << "/scenes/cantilever.json\", \"point\": [6.5, 0, 2.3], \"direction\": [0, 0, -1]}\n";
      pl << "{\"id\": " << i << ", \"command\": \"plan\", " << scene << ", " << object << ", \"seed\": " << i << "}\n";
    }
    pi << "{\"command\": \"ping\"}\n";
    // 20 batches of 10 candidates with the paper's guidance, validity without the robustness after placing
    for (int i = 0; i < 20; ++i) {
      sa << "{\"id\": " << i << ", \"command\": \"sample\", " << scene << ", " << object << ", \"model\": \"" << kSource
         << "/models/all.pt\", \"seed\": " << i << ", \"robustness_points\": 0}\n";
    }
  }
};
const Files& files() {
  static const Files f;
  return f;
}

void run(benchmark::State& state, const std::string& command) {
  if (std::system(command.c_str()) != 0) state.SkipWithError(("failed: " + command).c_str());
}

void BM_ValidateBatch(benchmark::State& state) {
  const std::string cmd = kPoise + " --no-gui validate " + kSource + "/scenes/table.json --object " + kSource +
                          "/scenes/objects/cube.json --poses " + files().poses +
                          " --robustness-points 0 > /dev/null 2>&1";
  for (auto _ : state) run(state, cmd);
  state.SetLabel("1,000 poses in one process");
}
void BM_ValidateProcess(benchmark::State& state) {
  const std::string cmd = kPoise + " --no-gui validate " + kSource + "/scenes/table.json --object " + kSource +
                          "/scenes/objects/cube.json --pose 0.3,0.1," + std::to_string(kCubeZ) +
                          ",0,0,0,1 --robustness-points 0 > /dev/null 2>&1";
  for (auto _ : state) run(state, cmd);
  state.SetLabel("one pose, one process");
}
// start-up: the front end alone (no LibTorch, VTK or Qt loaded)
void BM_Version(benchmark::State& state) {
  const std::string cmd = kPoise + " --version > /dev/null 2>&1";
  for (auto _ : state) run(state, cmd);
}
void BM_SceneValidate(benchmark::State& state) {
  const std::string cmd = kPoise + " --no-gui scene validate " + kSource + "/scenes/table.json > /dev/null 2>&1";
  for (auto _ : state) run(state, cmd);
}
void BM_Serve(benchmark::State& state) {
  const std::string* in[] = {&files().ping, &files().validate, &files().robustness,
                             &files().plan, &files().ping,     &files().sample};
  const std::string ml = state.range(0) >= 4 ? " --ml" : "";
  const std::string cmd = kPoise + " --no-gui serve" + ml + " < " + *in[state.range(0)] + " > /dev/null 2>&1";
  for (auto _ : state) run(state, cmd);
  const char* what[] = {"one ping (start-up)", "1,000 validate requests",   "1,000 robustness requests",
                        "1,000 plan requests", "--ml: one ping (start-up)", "--ml: 20 sample requests of 10"};
  state.SetLabel(what[state.range(0)]);
}

}  // namespace

BENCHMARK(BM_Version)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SceneValidate)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ValidateBatch)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ValidateProcess)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Serve)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
