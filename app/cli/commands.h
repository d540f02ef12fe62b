#pragma once
// The individual headless commands (each parses its own options from `args`).
#include <ostream>
#include <string>
#include <vector>

namespace poise::cli {

int sceneValidate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int sceneInfo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int sceneVary(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cloud(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int stability(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int robustness(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int validate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int plan(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int dataset(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int train(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int sample(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int evaluate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int modelInfo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int modelUpgrade(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int chart(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int serve(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int manual(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int completion(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int exportScene(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int compareSimulator(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int compareEngines(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace poise::cli
