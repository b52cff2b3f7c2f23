#include "launch/experiments/sar_pictures.hpp"

#include <fstream>
#include <map>
#include <string>

#include "launch/experiments/sar_report.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;

fs::path pictures_script(const fs::path& dir, double budget_s) {
  return dir / ("pictures_" + budget_name(budget_s) + "s.gp");
}

void write_sar_pictures(const agent::Scenario& s, const fs::path& out, double budget,
                        const std::vector<const SarOutcome*>& runs) {
  const std::string b = budget_name(budget);
  for (const SarOutcome* r : runs) {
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
  std::ofstream gp(pictures_script(out, budget));
  gp << "set terminal pngcairo size " << 700 * runs.size() << ",700 font 'sans,10' noenhanced\n"
     << "set output '" << (out / ("paths_" + b + "s.png")).string() << "'\n"
     << "set multiplot layout 1," << runs.size() << " title '" << s.name << ": UAV paths, budget "
     << b << " s'\n"
     << "set size ratio -1\nset xrange [0:" << s.side_m << "]\nset yrange [0:" << s.side_m
     << "]\nset key outside bottom center horizontal\n";
  for (const SarOutcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    if (r->failed)  // its allocation is drawn for the diagnosis, not as a result
      gp << "set title '" << r->gate << ": NOT A RESULT (the run failed, see sar.md)'\n";
    else
      gp << "set title '" << r->gate << (r->conflict_free ? ": conflict-free" : ": conflicts")
         << ", " << r->unassigned << " unassigned, " << r->served_by_deadline << "/"
         << r->with_deadline << " by deadline" << (r->valid ? "" : " (invalid run, see sar.md)")
         << "'\n";
    gp << "plot '" << (out / "obstacles.dat").string()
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
  for (const SarOutcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    gp << "set title '" << r->gate
       << (r->failed  ? ": NOT A RESULT"
           : r->valid ? ""
                      : " (invalid run)")
       << "'\n"
       << "plot '" << base
       << "/schedule.dat' using (($2+$3)/2):1:(($3-$2)/2):(0.3):($6==1?0xd00000:0x3070c0) "
       << "with boxxyerror lc rgb variable title 'service (red: conflict)', \\\n"
       << "  '' using ($5>=0?$5:1/0):1 with points pt 2 ps 1.2 lc rgb 'black' title 'deadline', "
          "\\\n"
       << "  '' using (($2+$3)/2):1:4 with labels font 'sans,7' notitle\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace tacc::launch
