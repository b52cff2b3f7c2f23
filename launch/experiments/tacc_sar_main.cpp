// tacc_sar: the paper's search-and-rescue study (section V, Fig. 5). For every budget B (the time
// the swarm has to communicate and schedule) and for ACBBA (always-transmit) and TACC (the learned
// gate), runs the scenario as agent processes over DDS on the realtime clock for B seconds
// (tacc_launch --clock realtime --frames B / frame), executes the allocation the swarm holds at
// the cut, and reports: conflict-free or not, path conflict points (survivors on more than one
// UAV's path), unassigned survivors, survivors served by their deadline. Writes
//   DIR/sar.csv, DIR/sar.md                        the side-by-side table
//   DIR/paths_<B>s.png, DIR/schedule_<B>s.png      Fig. 5's two pictures, ACBBA next to TACC
//   DIR/<gate>_<B>s/                               each run (tacc_launch's run directory)
//   tacc_sar --scenario FILE --policy FILE --out DIR [--budgets 0.5,1] [--seed S] [--quiet]
// Execution: when the budget is spent each UAV flies its path in order at its speed from its start
// and serves each survivor for the survivor's service time; a survivor held by several UAVs counts
// as served by the first to arrive. (The allocator's deadline check reads eq. 22-24 with direct
// distances from the start, agent/allocation/scoring.hpp; the flown tour is longer, so a survivor
// can be late here although its allocation was deadline-feasible.) Exit codes: 0 done, 2 bad input,
// 1 a run failed, 130 interrupted.
#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/common/paths.hpp"
#include "agent/node/agent_node.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/run_summary.pb.h"
#include "launch/process/processes.hpp"

namespace {

namespace fs = std::filesystem;
using namespace tacc;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

int usage_error(const std::string& what) {
  std::cerr << "tacc_sar: " << what
            << "\nusage: tacc_sar --scenario FILE --policy FILE --out DIR [--budgets 0.5,1] "
               "[--seed S] [--quiet]\n";
  return 2;
}

// One UAV's flight: what it serves and when.
struct Visit {
  int agent = 0, task = 0;
  double arrive_s = 0.0, leave_s = 0.0;
};

struct Outcome {
  std::string gate;
  double budget_s = 0;
  int frames = 0;
  bool conflict_free = false;
  int conflict_points = 0;  // survivors on more than one path
  int unassigned = 0;
  int with_deadline = 0, served_by_deadline = 0;
  int served = 0;           // survivors some UAV reaches
  double makespan_s = 0.0;  // when the last survivor is served
  int lost_nodes = 0;
  double overhead = 0.0;  // bytes per frame during the budget
  std::vector<Visit> visits;
  std::vector<int> holders;  // per task: how many paths hold it
  std::vector<double> first_arrival;
};

// `start_s`: when the UAVs leave (the budget spent on communication and scheduling).
Outcome execute(const agent::Scenario& s, const idl::RunSummary& sum, double start_s) {
  Outcome o;
  o.holders.assign(s.num_tasks(), 0);
  o.first_arrival.assign(s.num_tasks(), std::numeric_limits<double>::infinity());
  for (const auto& a : sum.assignments()) {
    if (a.agent() < 0 || a.agent() >= s.num_agents()) continue;
    const agent::AgentSpec& u = s.agents[a.agent()];
    agent::Vec2 at = u.start;
    double t = start_s;
    for (int k : a.path()) {
      if (k < 0 || k >= s.num_tasks()) continue;
      const agent::TaskSpec& task = s.tasks[k];
      t += agent::distance(at, task.position) / u.speed_mps;
      Visit v{a.agent(), k, t, t + task.service_time_s};
      t = v.leave_s;
      at = task.position;
      o.visits.push_back(v);
      ++o.holders[k];
      o.first_arrival[k] = std::min(o.first_arrival[k], v.arrive_s);
      o.makespan_s = std::max(o.makespan_s, v.leave_s);
    }
  }
  for (int k = 0; k < s.num_tasks(); ++k) {
    if (o.holders[k] == 0) ++o.unassigned;
    if (o.holders[k] > 1) ++o.conflict_points;
    if (o.holders[k] > 0) ++o.served;
    if (s.tasks[k].deadline_s) {
      ++o.with_deadline;
      if (o.first_arrival[k] <= *s.tasks[k].deadline_s) ++o.served_by_deadline;
    }
  }
  o.conflict_free = o.conflict_points == 0;
  o.lost_nodes = sum.lost_nodes_size();
  o.overhead = sum.metrics().overhead_bytes_per_step();
  return o;
}

std::string budget_name(double b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", b);
  return buf;
}

// Data files and a gnuplot script for one budget: the map (paths, survivors) and the schedule.
void write_pictures(const agent::Scenario& s, const fs::path& out, double budget,
                    const std::vector<const Outcome*>& runs) {
  const std::string b = budget_name(budget);
  for (const Outcome* r : runs) {
    const fs::path base = out / (r->gate + "_" + b + "s");
    std::ofstream paths(base / "paths.dat"), tasks(base / "tasks.dat"),
        sched(base / "schedule.dat");
    std::map<int, std::vector<const Visit*>> by_agent;
    for (const Visit& v : r->visits) by_agent[v.agent].push_back(&v);
    for (const auto& u : s.agents) {
      paths << u.start.x << " " << u.start.y << " " << u.id << "\n";
      for (const Visit* v : by_agent[u.id])
        paths << s.tasks[v->task].position.x << " " << s.tasks[v->task].position.y << " " << u.id
              << "\n";
      paths << "\n\n";
    }
    // status: 0 served in time (or no deadline), 1 late, 2 unassigned, 3 conflict point
    for (const auto& t : s.tasks) {
      int status = 0;
      if (r->holders[t.id] == 0)
        status = 2;
      else if (r->holders[t.id] > 1)
        status = 3;
      else if (t.deadline_s && r->first_arrival[t.id] > *t.deadline_s)
        status = 1;
      tasks << t.position.x << " " << t.position.y << " " << t.id << " " << status << "\n";
    }
    for (const Visit& v : r->visits) {
      const auto& d = s.tasks[v.task].deadline_s;
      sched << v.agent << " " << v.arrive_s << " " << v.leave_s << " " << v.task << " "
            << (d ? *d : -1.0) << " " << (r->holders[v.task] > 1 ? 1 : 0) << "\n";
    }
  }
  std::ofstream obs(out / "obstacles.dat");
  for (const auto& poly : s.obstacles) {
    for (const auto& p : poly) obs << p.x << " " << p.y << "\n";
    if (!poly.empty()) obs << poly.front().x << " " << poly.front().y << "\n";
    obs << "\n";
  }
  std::ofstream gp(out / ("pictures_" + b + "s.gp"));
  gp << "set terminal pngcairo size " << 700 * runs.size() << ",700 font 'sans,10' noenhanced\n"
     << "set output '" << (out / ("paths_" + b + "s.png")).string() << "'\n"
     << "set multiplot layout 1," << runs.size() << " title '" << s.name << ": UAV paths, budget "
     << b << " s'\n"
     << "set size ratio -1\nset xrange [0:" << s.side_m << "]\nset yrange [0:" << s.side_m
     << "]\nset key outside bottom center horizontal\n";
  for (const Outcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    gp << "set title '" << r->gate << (r->conflict_free ? ": conflict-free" : ": conflicts") << ", "
       << r->unassigned << " unassigned, " << r->served_by_deadline << "/" << r->with_deadline
       << " by deadline'\n"
       << "plot '" << (out / "obstacles.dat").string()
       << "' with filledcurves closed lc rgb '#cccccc' title 'obstacle', \\\n"
       << "  '" << base << "/paths.dat' using 1:2:3 with linespoints lc variable pt 7 ps 0.4 "
       << "notitle, \\\n"
       << "  '" << base << "/tasks.dat' using 1:($4==0?$2:1/0) with points pt 5 ps 1.2 lc rgb "
       << "'#2a9d2a' title 'served in time', \\\n"
       << "  '' using 1:($4==1?$2:1/0) with points pt 5 ps 1.2 lc rgb '#e09000' title 'late', \\\n"
       << "  '' using 1:($4==2?$2:1/0) with points pt 4 ps 1.4 lc rgb '#777777' title "
       << "'unassigned', \\\n"
       << "  '' using 1:($4==3?$2:1/0) with points pt 9 ps 1.6 lc rgb '#d00000' title "
       << "'conflict point', \\\n"
       << "  '' using 1:2:3 with labels offset 0.9,0.9 font 'sans,8' notitle\n";
  }
  gp << "unset multiplot\nreset\n"
     << "set terminal pngcairo size " << 700 * runs.size() << ",500 font 'sans,10' noenhanced\n"
     << "set output '" << (out / ("schedule_" + b + "s.png")).string() << "'\n"
     << "set multiplot layout 1," << runs.size() << " title '" << s.name
     << ": task time schedule, budget " << b << " s'\n"
     << "set xlabel 'time (s)'\nset ylabel 'UAV'\nset yrange [-1:" << s.num_agents()
     << "]\nset ytics 1\nset key outside bottom center horizontal\nset style fill solid 0.6\n";
  for (const Outcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    gp << "set title '" << r->gate << "'\n"
       << "plot '" << base
       << "/schedule.dat' using (($2+$3)/2):1:(($3-$2)/2):(0.3):($6==1?0xd00000:0x3070c0) "
       << "with boxxyerror lc rgb variable title 'service (red: conflict)', \\\n"
       << "  '' using ($5>=0?$5:1/0):1 with points pt 2 ps 1.2 lc rgb 'black' title 'deadline', "
          "\\\n"
       << "  '' using (($2+$3)/2):1:4 with labels font 'sans,7' notitle\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace

int main(int argc, char** argv) {
  auto flags =
      Flags::parse(argc, argv, {"scenario", "policy", "out", "budgets", "seed"}, {"quiet"});
  if (!flags) return usage_error(flags.error().message);
  for (const char* f : {"scenario", "policy", "out"})
    if (!flags->has(f)) return usage_error(std::string("--") + f + " is required");
  std::vector<double> budgets;
  {
    std::stringstream ss(flags->get_or("budgets", "0.5,1"));
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const double b = std::strtod(item.c_str(), &end);
      if (end == item.c_str() || *end != '\0' || !(b > 0 && b <= 3600))
        return usage_error(
            "--budgets: each budget must be a number of seconds in (0, 3600], got '" + item + "'");
      budgets.push_back(b);
    }
    if (budgets.empty()) return usage_error("--budgets: empty");
  }
  const fs::path scenario_path = fs::absolute(*flags->get("scenario"));
  auto file = agent::load_scenario_file(scenario_path.string());
  if (!file) {
    std::cerr << "tacc_sar: " << file.error().message << "\n";
    return 2;
  }
  auto seed = flags->get_uint64("seed", file->seed());
  if (!seed) return usage_error(seed.error().message);
  auto s = agent::resolve_scenario(*file, *seed);
  if (!s) {
    std::cerr << "tacc_sar: invalid scenario:\n" << s.error().message << "\n";
    return 2;
  }
  const fs::path policy = fs::absolute(*flags->get("policy"));
  if (auto g = agent::parse_gate("policy:" + policy.string()); !g)
    return usage_error(g.error().message);
  const fs::path out = fs::absolute(*flags->get("out"));
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "tacc_sar: cannot create " << out << ": " << ec.message() << "\n";
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const bool quiet = flags->has("quiet");
  const double frame_s = s->channel.frame_duration_s();
  const fs::path bin = tacc::self_dir();
  const std::vector<std::pair<std::string, std::string>> gates{
      {"acbba", "full"}, {"tacc", "policy:" + policy.string()}};

  std::vector<Outcome> outcomes;
  for (double b : budgets)
    for (const auto& [name, gate] : gates) {
      if (g_signal) return 130;
      const int frames = std::max(1, static_cast<int>(std::floor(b / frame_s + 1e-9)));
      const fs::path dir = out / (name + "_" + budget_name(b) + "s");
      if (!quiet)
        std::fprintf(
            stderr,
            "tacc_sar: %s, budget %s s (%d frames of %.2f ms), realtime, %d agent processes\n",
            name.c_str(), budget_name(b).c_str(), frames, 1e3 * frame_s, s->num_agents());
      const int status = launch::run_to_completion(
          {(bin / "tacc_launch").string(), "--scenario", scenario_path.string(), "--out",
           dir.string(), "--clock", "realtime", "--nodes", "process", "--frames",
           std::to_string(frames), "--seed", std::to_string(*seed), "--gate", gate, "--quiet"},
          out / (name + "_" + budget_name(b) + "s.log"), &g_signal);
      if (status < 0) return 1;
      if (g_signal) return 130;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::cerr << "tacc_sar: the " << name << " run for " << budget_name(b) << " s failed ("
                  << launch::describe_status(status) << "); see " << dir << "\n";
        return 1;
      }
      idl::RunSummary sum;
      if (!read_json_file((dir / "summary.json").string(), &sum)) {
        std::cerr << "tacc_sar: " << (dir / "summary.json") << " unreadable\n";
        return 1;
      }
      Outcome o = execute(*s, sum, b);
      o.gate = name;
      o.budget_s = b;
      o.frames = frames;
      outcomes.push_back(std::move(o));
    }

  std::ofstream csv(out / "sar.csv");
  csv << "budget_s,gate,frames,conflict_free,path_conflict_points,unassigned,served,"
         "with_deadline,served_by_deadline,makespan_s,overhead_bytes_per_frame,lost_nodes\n";
  std::ostringstream md;
  md << "# " << s->name << " (seed " << *seed << "): " << s->num_agents() << " UAVs, "
     << s->num_tasks() << " survivors, agent processes on the realtime clock\n\n"
     << "| budget | gate | frames | conflict-free | path conflict points | unassigned | served by "
        "deadline | all served by | overhead (B/frame) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Outcome& o : outcomes) {
    csv << o.budget_s << "," << o.gate << "," << o.frames << "," << (o.conflict_free ? 1 : 0) << ","
        << o.conflict_points << "," << o.unassigned << "," << o.served << "," << o.with_deadline
        << "," << o.served_by_deadline << "," << o.makespan_s << "," << o.overhead << ","
        << o.lost_nodes << "\n";
    char row[256];
    std::snprintf(row, sizeof row, "| %s s | %s | %d | %s | %d | %d | %d/%d | %.0f s | %.0f |\n",
                  budget_name(o.budget_s).c_str(), o.gate.c_str(), o.frames,
                  o.conflict_free ? "yes" : "no", o.conflict_points, o.unassigned,
                  o.served_by_deadline, o.with_deadline, o.makespan_s, o.overhead);
    md << row;
  }
  std::ofstream(out / "sar.md") << md.str();
  bool pictures = true;
  for (double b : budgets) {
    std::vector<const Outcome*> runs;
    for (const Outcome& o : outcomes)
      if (o.budget_s == b) runs.push_back(&o);
    write_pictures(*s, out, b, runs);
    const fs::path gp = out / ("pictures_" + budget_name(b) + "s.gp");
    // No shell: paths with spaces or quotes stay one argument.
    const int st =
        launch::run_to_completion({"/usr/bin/gnuplot", gp.string()}, out / "pictures.log");
    pictures &= st >= 0 && WIFEXITED(st) && WEXITSTATUS(st) == 0;
  }
  std::cout << md.str();
  std::fprintf(stderr, "tacc_sar: %s/sar.{csv,md}%s\n", out.c_str(),
               pictures ? ", paths_*.png, schedule_*.png"
                        : " (pictures not drawn: gnuplot missing or failed, see pictures.log)");
  return 0;
}
