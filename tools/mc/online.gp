# Isolation rate and latency of the online health engine against F/N, from
# scripts/online-figures.sh's CSVs. Usage: gnuplot -e "dir='docs/figures'" tools/mc/online.gp

if (!exists("dir")) dir = "docs/figures"
set datafile separator comma
set terminal pngcairo size 1500,520 font "DejaVu Sans,11"
set key below box
set grid
set xrange [0.5:10.5]
set xtics 1
set xlabel "F/N (fault magnitude / sensor sigma)"

is(col, name) = strcol(col) eq name
pct(count) = 100.0 * column(count) / column(4)
lat(col) = column(col) >= 0 ? column(col) : 1/0

titles = "1-2 1-4 1"
names = "double fault 1-2 (124 deg)|double fault 1-4 (78 deg)|single fault on sensor 1"

set output dir."/online_isolation.png"
set multiplot layout 1,3 title "Exactly the faulty set isolated within 50 epochs, nothing else (500 trials per point)"
set yrange [0:105]
set ylabel "% of trials"
do for [i=1:3] {
  case = word(titles, i)
  f(m) = dir."/online_sweep_".case."_".m.".csv"
  set title case eq "1" ? "single fault on sensor 1" : "double fault ".case." (same sign)"
  plot f("sequential") using 3:(pct(6)) with linespoints lw 2 pt 7 title "sequential", \
       f("modified-epsa") using 3:(pct(6)) with linespoints lw 2 pt 5 title "modified-epsa, 3 of 5", \
       f("epsa") using 3:(pct(6)) with linespoints lw 2 pt 9 title "epsa, 3 of 5", \
       f("sequential") using 3:(pct(7)) with linespoints lw 1 dt 2 pt 1 lc rgb "gray30" title "sequential: a healthy sensor latched"
}
unset multiplot

set output dir."/online_latency.png"
set multiplot layout 1,3 title "Isolation latency, epochs after onset (median solid, p95 dashed; successful trials)"
set yrange [0:52]
set ylabel "epochs"
do for [i=1:3] {
  case = word(titles, i)
  f(m) = dir."/online_sweep_".case."_".m.".csv"
  set title case eq "1" ? "single fault on sensor 1" : "double fault ".case." (same sign)"
  plot f("sequential") using 3:(lat(9)) with linespoints lw 2 pt 7 lc 1 title "sequential", \
       f("sequential") using 3:(lat(10)) with lines lw 1 dt 2 lc 1 notitle, \
       f("modified-epsa") using 3:(lat(9)) with linespoints lw 2 pt 5 lc 2 title "modified-epsa", \
       f("modified-epsa") using 3:(lat(10)) with lines lw 1 dt 2 lc 2 notitle, \
       f("epsa") using 3:(lat(9)) with linespoints lw 2 pt 9 lc 3 title "epsa", \
       f("epsa") using 3:(lat(10)) with lines lw 1 dt 2 lc 3 notitle
}
unset multiplot
