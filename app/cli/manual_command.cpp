// `manual` and `completion`: the poise(1) page and the bash completion script, made from the option tables
// every command declares (cli/command_line.h), so that they say what --help says.
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "poise/base/data_files.h"
#include "poise/base/file_io.h"
#include "poise/version.h"

namespace poise::cli {
namespace {

struct Documented {
  std::string words;  // "scene validate", "dataset merge"
  std::string summary;
  CommandSpec spec;
};

std::vector<std::string> splitWords(const std::string& s) {
  std::vector<std::string> w;
  std::istringstream in(s);
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

// every command's declaration, asked for by running it with --help; `dataset merge` is a form of `dataset`
// with its own table, asked for by name
std::vector<Documented> documentedCommands() {
  std::vector<Documented> list;
  std::ostringstream sink;
  auto ask = [&](const std::string& words, const std::string& summary) {
    HelpCapture capture;
    std::vector<std::string> args = splitWords(words);
    args.push_back("--help");
    run(args, sink, sink);
    if (!capture.specs.empty()) list.push_back({words, summary, capture.specs.front()});
  };
  for (const auto& c : commandSummaries()) {
    ask(c.words, c.summary);
    if (c.words == "dataset") ask("dataset merge", "join the work units of shard folders into one dataset folder");
  }
  return list;
}

// troff: backslashes escaped, hyphens made minus signs where they are typed (options), control characters
// at a line's start neutralised
std::string troff(const std::string& text, bool minus) {
  std::string out;
  bool lineStart = true;
  for (char c : text) {
    if (lineStart && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\')
      out += "\\e";
    else if (c == '-' && minus)
      out += "\\-";
    else
      out += c;
    lineStart = c == '\n';
  }
  return out;
}

std::string manualPage() {
  std::ostringstream m;
  m << ".TH POISE 1 \"\" \"poise " << kVersion << "\" \"Poise manual\"\n"
    << ".SH NAME\npoise \\- stable object placement planning with physics\\-guided diffusion\n"
    << ".SH SYNOPSIS\n.B poise\n.RI [ scene.json ]\n.br\n.B poise \\-\\-no\\-gui\n.I command\n.RI [ options ]\n"
    << ".br\n.B poise \\-\\-version\n"
    << ".SH DESCRIPTION\n"
       "Poise builds and checks multi\\-object scenes, computes where they can take load (robustness "
       "heatmaps), generates training data with an expert planner, trains and samples a diffusion model of "
       "stable object placements with physics guidance, and evaluates it. Without arguments, or with a scene "
       "file, it opens the workbench; with \\fB\\-\\-no\\-gui\\fR it runs one of the commands below headless.\n"
       ".PP\nForces are in newtons, lengths in metres, z is up. Outputs given with \\fB\\-\\-out\\fR are written "
       "atomically: on failure no output file is written and one already there is kept.\n"
       ".SH COMMANDS\n";
  for (const Documented& d : documentedCommands()) {
    m << ".SS \"" << troff(d.words, true) << "\"\n" << troff(d.summary, false) << ".\n.PP\n";
    std::istringstream usage(d.spec.usage);
    bool first = true;
    for (std::string line; std::getline(usage, line);) {
      const auto begin = line.find_first_not_of(' ');
      if (begin == std::string::npos) continue;
      m << (first ? "" : ".br\n") << "\\fBpoise \\-\\-no\\-gui\\fR " << troff(line.substr(begin), true) << "\n";
      first = false;
    }
    m << ".PP\n" << troff(d.spec.summary, false) << "\n";
    for (const OptionSpec& o : d.spec.options) {
      m << ".TP\n.B \\-\\-" << troff(o.name, true);
      if (!o.valueName.empty()) m << " \" \" \\fI" << troff(o.valueName, false) << "\\fR";
      m << "\n" << troff(o.help, false);
      if (!o.defaultValue.empty()) m << " (default: " << troff(o.defaultValue, false) << ")";
      m << "\n";
    }
    if (!d.spec.epilogue.empty()) m << ".PP\n.nf\n" << troff(d.spec.epilogue, false) << ".fi\n";
  }
  m << ".SH \"SHORT NAMES AND THE DATA FOLDER\"\n"
       "A scene, object or model argument that names no file and has neither a slash nor a dot is the short "
       "name of a shipped file: \\fBtable\\fR is \\fIscenes/table.json\\fR, \\fBcube\\fR "
       "\\fIscenes/objects/cube.json\\fR, \\fBall\\fR \\fImodels/all.pt\\fR, all in the data folder. The data "
       "folder is \\fB$POISE_DATA_DIR\\fR if set; else \\fI../share/poise\\fR beside the executable (an installed "
       "Poise, e.g. /usr/share/poise); else the source tree a build was made from. For example:\n"
       ".PP\n.nf\n.RS\npoise \\-\\-no\\-gui sample table \\-\\-model all \\-\\-out placements.json\n.RE\n.fi\n"
       ".SH ENVIRONMENT\n.TP\n.B POISE_DATA_DIR\nthe data folder (its \\fIscenes/\\fR and \\fImodels/\\fR), "
       "instead of the installed or source one.\n"
       ".SH \"EXIT STATUS\"\n.TP\n0\nsuccess\n.TP\n1\nthe task failed (e.g. no valid placement); a failed plan or "
       "sample prints its report on stdout\n.TP\n2\nbad input or usage: the message names the file, field and value\n"
       ".SH FILES\n.TP\n.I /usr/share/poise/scenes\nthe benchmark scenes and, in \\fIobjects/\\fR, the objects to "
       "place: "
       "cube, plate, bracket\n"
       ".TP\n.I /usr/share/poise/models\nthe trained models, each with its card (\\fI.md\\fR)\n"
       ".TP\n.I /usr/share/doc/poise\nthe file formats, the planner, the model files and the reproduction reports\n";
  return m.str();
}

std::string shellWords(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

// _poise_options: the words each command takes
void writeOptionsFunction(std::ostream& b, const std::vector<Documented>& docs) {
  b << "_poise_options() {\n  case \"$1\" in\n";
  for (const Documented& d : docs) {
    std::vector<std::string> names;
    for (const OptionSpec& o : d.spec.options) names.push_back("--" + o.name);
    names.push_back("--help");
    b << "    \"" << d.words << "\") echo \"" << shellWords(names) << "\" ;;\n";
  }
  b << "  esac\n}\n\n";
}

// _poise_values: the values of the options that list them
void writeValuesFunction(std::ostream& b, const std::vector<Documented>& docs) {
  b << "# the values of one option, and status 0, when they are listed: fixed words, or the shipped names\n"
       "# (files too); else status 1 (a file or a number follows)\n"
       "_poise_values() {\n  case \"$1 $2\" in\n";
  const std::string objects = shellWords(shippedNames(DataKind::Object));
  const std::string models = shellWords(shippedNames(DataKind::Model));
  for (const Documented& d : docs) {
    for (const OptionSpec& o : d.spec.options) {
      std::string values;
      if (o.valueName.find('|') != std::string::npos) {
        values = o.valueName;
        std::replace(values.begin(), values.end(), '|', ' ');
      } else if (o.name == "object") {
        values = objects;
      } else if (o.name == "model") {
        values = models;
      } else if (!o.completions.empty()) {
        values = shellWords(o.completions);
      } else {
        continue;
      }
      b << "    \"" << d.words << " --" << o.name << "\") echo \"" << values << "\" ;;\n";
    }
  }
  b << "    *) return 1 ;;\n  esac\n}\n\n";
}

// _poise: the completion itself (commands, subcommands, options, their values, scene names, files)
void writeCompletionFunction(std::ostream& b, const std::vector<Documented>& docs) {
  const std::string scenes = shellWords(shippedNames(DataKind::Scene));
  std::set<std::string> first, takesScene;
  std::map<std::string, std::string> second;
  for (const Documented& d : docs) {
    const auto w = splitWords(d.words);
    first.insert(w[0]);
    if (w.size() > 1) second[w[0]] += (second[w[0]].empty() ? "" : " ") + w[1];
    if (d.spec.usage.find("<scene.json>") != std::string::npos) takesScene.insert(d.words);
  }
  b << "_poise() {\n"
       "  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}\n"
       "  local i w cmd=\"\" headless=0\n"
       "  COMPREPLY=()\n"
       "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
       "    w=${COMP_WORDS[i]}\n"
       "    case \"$w\" in\n"
       "      --no-gui) headless=1 ;;\n"
       "      -*) ;;\n"
       "      *) case \"$cmd\" in\n"
       "           \"\") cmd=$w ;;\n";
  for (const auto& [word, subs] : second) {
    b << "           " << word << ") [[ \" " << subs << " \" == *\" $w \"* ]] && cmd=\"" << word << " $w\" ;;\n";
  }
  b << "         esac ;;\n"
       "    esac\n"
       "  done\n"
       "  if ((!headless)); then\n"
       "    [[ $cur == -* ]] && COMPREPLY=($(compgen -W \"--no-gui --version --help\" -- \"$cur\"))\n"
       "    return 0\n"
       "  fi\n"
       "  if [[ -z $cmd ]]; then\n"
       "    COMPREPLY=($(compgen -W \""
    << shellWords(std::vector<std::string>(first.begin(), first.end()))
    << " --raise-limits --version --help\" -- \"$cur\"))\n"
       "    return 0\n"
       "  fi\n"
       "  case \"$cmd\" in\n";
  for (const auto& [word, subs] : second) {
    b << "    " << word << ") if [[ $cur != -* && $prev == " << word << " ]]; then COMPREPLY=($(compgen -W \"" << subs
      << "\" -- \"$cur\")); return 0; fi ;;\n";
  }
  b << "  esac\n"
       "  local values\n"
       "  if [[ $prev == --* ]] && values=$(_poise_values \"$cmd\" \"$prev\"); then\n"
       "    COMPREPLY=($(compgen -W \"$values\" -- \"$cur\"))\n"
       "    [[ $prev == --object || $prev == --model ]] && COMPREPLY+=($(compgen -f -- \"$cur\"))\n"
       "    return 0\n"
       "  fi\n"
       "  if [[ $cur == -* ]]; then\n"
       "    COMPREPLY=($(compgen -W \"$(_poise_options \"$cmd\") --raise-limits\" -- \"$cur\"))\n"
       "    return 0\n"
       "  fi\n"
       "  case \"$cmd\" in\n    ";
  bool firstScene = true;
  for (const auto& w : takesScene) {
    b << (firstScene ? "" : "|") << "\"" << w << "\"";
    firstScene = false;
  }
  b << ") COMPREPLY=($(compgen -W \"" << scenes
    << "\" -- \"$cur\")) ;;\n"
       "  esac\n"
       "  COMPREPLY+=($(compgen -f -- \"$cur\"))\n"
       "  return 0\n"
       "}\n\n"
       "complete -o default -F _poise poise poise-full\n";
}

std::string bashCompletion() {
  const std::vector<Documented> docs = documentedCommands();
  std::ostringstream b;
  b << "# bash completion for poise " << kVersion
    << ", made by `poise --no-gui completion bash` from its commands' option tables\n\n";
  writeOptionsFunction(b, docs);
  writeValuesFunction(b, docs);
  writeCompletionFunction(b, docs);
  return b.str();
}

// prints `text`, or writes it to --out
int emit(const CommandLine& cl, const std::string& text, std::ostream& out, std::ostream& err) {
  if (const auto path = cl.value("out")) {
    writeFileAtomically(*path, text);
    err << "wrote " << *path << "\n";
  } else {
    out << text;
  }
  return kSuccess;
}

}  // namespace

int manual(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("manual [--out poise.1]",
                 "Writes the poise(1) manual page (troff, man(7) macros): every command with its usage,\n"
                 "description and options, from the same option tables that --help prints. View it with\n"
                 "`man -l poise.1`.",
                 {{"out", "FILE", "the page (written atomically); default: standard output", ""}}, 0, 0);
  if (cl.helpPrinted(args, out)) return kSuccess;
  cl.checkOutput("out");
  return emit(cl, manualPage(), out, err);
}

int completion(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("completion bash [--out poise]",
                 "Writes the bash completion script: commands, their options, the values of options that take\n"
                 "one of a few words, and the shipped scene, object and model names. Load it with\n"
                 "`source <(poise --no-gui completion bash)` or install it in\n"
                 "/usr/share/bash-completion/completions/poise.",
                 {{"out", "FILE", "the script (written atomically); default: standard output", ""}}, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  if (cl.positional()[0] != "bash") {
    throw UsageError("\"" + cl.positional()[0] + "\": the only shell is bash (`poise --no-gui completion bash`)");
  }
  cl.checkOutput("out");
  return emit(cl, bashCompletion(), out, err);
}

}  // namespace poise::cli
