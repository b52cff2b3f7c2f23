#include "launch/experiments/sar_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "launch/experiments/sar_report.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;

namespace {

// A colour per UAV that its neighbours in the list can be told from: 20 hand-picked colours
// (dark enough on white, none of them red: red marks conflicts), then hues a golden angle apart.
uint32_t uav_colour(int id) {
  static constexpr uint32_t kPalette[] = {0x1f77b4, 0x006d5b, 0x2ca02c, 0x9467bd, 0xff7f0e,
                                          0x17becf, 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22,
                                          0x393b79, 0x00008b, 0x637939, 0x7b4173, 0x8c6d31,
                                          0x3182bd, 0x4d4d00, 0x31a354, 0x756bb1, 0x636363};
  constexpr int kN = sizeof(kPalette) / sizeof(kPalette[0]);
  if (id < kN) return kPalette[id];
  const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;  // HSV, s = 0.8, v = 0.75
  const double v = 0.75, c = v * 0.8, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1)), m = v - c;
  const int sector = static_cast<int>(h) % 6;
  const double rgb[6][3] = {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}};
  auto byte = [&](double f) { return static_cast<uint32_t>(std::lround((f + m) * 255)); };
  return byte(rgb[sector][0]) << 16 | byte(rgb[sector][1]) << 8 | byte(rgb[sector][2]);
}

}  // namespace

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
      const uint32_t colour = uav_colour(u.id);
      paths << u.start.x << " " << u.start.y << " " << u.id << " " << colour << "\n";
      for (const Visit* v : by_agent[u.id])
        paths << s.tasks[v->task].position.x << " " << s.tasks[v->task].position.y << " " << u.id
              << " " << colour << "\n";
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
    // agent, arrive, leave, task, deadline (-1: none), conflict, colour (the UAV's; red: conflict)
    for (const Visit& v : r->visits) {
      const auto& d = s.tasks[v.task].deadline_s;
      const bool conflict = r->holders[v.task] > 1;
      sched << v.agent << " " << v.arrive_s << " " << v.leave_s << " " << v.task << " "
            << (d ? *d : -1.0) << " " << (conflict ? 1 : 0) << " "
            << (conflict ? 0xd00000u : uav_colour(v.agent)) << "\n";
    }
  }
  std::ofstream starts(out / "uavs.dat");
  for (const auto& u : s.agents)
    starts << u.start.x << " " << u.start.y << " UAV" << u.id << " " << uav_colour(u.id) << "\n";
  std::ofstream zones(out / "zones.dat");
  for (const auto& z : s.interference_zones)
    zones << z.center.x << " " << z.center.y << " " << z.radius_m << " " << z.noise_rise_db << "\n";
  if (s.interference_zones.empty()) zones << "-1e9 -1e9 1 0\n";  // gnuplot refuses an empty file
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
     << "]\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset key outside bottom center horizontal\n";
  char overhead[64];
  for (const SarOutcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    std::snprintf(overhead, sizeof overhead, "%.0f B/frame", r->overhead);
    if (r->failed)  // its allocation is drawn for the diagnosis, not as a result
      gp << "set title '" << r->gate << ": NOT A RESULT (the run failed, see sar.md)'\n";
    else
      gp << "set title '" << r->gate << (r->conflict_free ? ": conflict-free" : ": conflicts")
         << ", " << r->unassigned << " unassigned, " << r->served_by_deadline << "/"
         << r->with_deadline << " by deadline, " << overhead
         << (r->valid ? "" : " (invalid run, see sar.md)") << "'\n";
    gp << "plot '" << (out / "zones.dat").string()
       << "' using 1:2:3 with circles fs transparent solid 0.12 noborder lc rgb '#8040c0' "
       << "title 'interference zone', \\\n"
       << "  '" << (out / "obstacles.dat").string()
       << "' with filledcurves closed lc rgb '#cccccc' title 'obstacle', \\\n"
       << "  '" << base << "/paths.dat' using 1:2:4 with linespoints lc rgb variable pt 7 ps 0.4 "
       << "notitle, \\\n"
       << "  '" << (out / "uavs.dat").string()
       << "' using 1:2:3:4 with labels tc rgb variable offset 0,-0.9 font 'sans,8' notitle, \\\n"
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
     << "set xlabel 'time since the start of the mission (s)'\nset ylabel 'UAV'\nset yrange [-1:"
     << s.num_agents()
     << "]\nset ytics 0,1," << std::max(0, s.num_agents() - 1) << "\nset key outside bottom center horizontal\nset style fill solid 0.6\n";
  for (const SarOutcome* r : runs) {
    const std::string base = (out / (r->gate + "_" + b + "s")).string();
    std::snprintf(overhead, sizeof overhead, "%.0f B/frame", r->overhead);
    gp << "set title '" << r->gate
       << (r->failed ? ": NOT A RESULT"
                     : ": " + std::to_string(r->served_by_deadline) + "/" +
                           std::to_string(r->with_deadline) + " by deadline, " + overhead +
                           (r->valid ? "" : " (invalid run)"))
       << "'\n"
       << "plot '" << base << "/schedule.dat' using (($2+$3)/2):1:(($3-$2)/2):(0.3):7 "
       << "with boxxyerror lc rgb variable title 'service, in the UAV colour (red: conflict)', "
          "\\\n"
       << "  '' using ($5>=0?$3:1/0):1:($5-$3):(0) with vectors nohead dt 3 lc rgb "
          "'#555555' notitle, \\\n"
       << "  '' using ($5>=0?$5:1/0):1 with points pt 2 ps 1.2 lc rgb 'black' "
          "title 'its deadline', \\\n"
       << "  '' using (($2+$3)/2):1:4 with labels font 'sans,7' notitle, \\\n"
       << "  '' using ($5>=0?$5:1/0):($1+0.35):(sprintf('d%d', int($4))) with labels font 'sans,6' "
          "notitle\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace tacc::launch
