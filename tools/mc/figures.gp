# The curves of the paper's Figs. 5 and 7-10 from rimu-mc's CSVs: ours as lines, the values
# the paper quotes as markers (triangles: the paper gives only a bound).
# Usage: gnuplot -e "dir='docs/figures'" tools/mc/figures.gp

if (!exists("dir")) dir = "docs/figures"
set datafile separator comma
set terminal pngcairo size 820,640 font "DejaVu Sans,11"
set key below box
set bmargin 8
set grid
set xrange [0.5:10.5]
set xtics 1
set yrange [0:105]
set xlabel "F/N (fault magnitude / sensor sigma)"
set ylabel "% of trials"

sweep12 = dir."/sweep_1-2.csv"
sweep14 = dir."/sweep_1-4.csv"
single1 = dir."/sweep_1.csv"
quotes = dir."/paper_quotes.csv"

is(col, name) = strcol(col) eq name
pct(count) = 100.0 * column(count) / column(4)
quote(fig, method, quantity, bound) = \
  (is(1, fig) && is(4, method) && is(5, quantity) && is(6, bound)) ? column(7) : NaN

set output dir."/fig5_pair12_epsa.png"
set title "Fig. 5: double fault 1-2 (124.18 deg), EPSA"
plot sweep12 using 3:(is(1, "epsa") ? pct(5) : NaN) with linespoints lw 2 pt 7 title "detected (fault 1, 2 or 3)", \
     sweep12 using 3:(is(1, "epsa") ? pct(11) : NaN) with linespoints lw 2 pt 5 title "sensor 1 isolated", \
     sweep12 using 3:(is(1, "epsa") && column(5) > 0 ? 100.0 * column(11) / column(5) : NaN) with linespoints lw 2 dt 2 pt 4 title "sensor 1 isolated, % of detected", \
     quotes using 3:(quote("Fig. 5", "epsa", "isolation_of_detected", "below")) with points pt 11 ps 2.5 lc rgb "black" title "paper: below 50% of detected"

set output dir."/fig7_pair14_detection.png"
set title "Fig. 7: double fault 1-4 (78.43 deg), detection"
plot sweep14 using 3:(is(1, "epsa") ? pct(5) : NaN) with linespoints lw 2 pt 7 title "detected (EPSA = Modified-EPSA)", \
     sweep14 using 3:(is(1, "epsa") ? pct(6) : NaN) with linespoints lw 2 pt 5 title "EPSA: classified single (fault 1)", \
     sweep14 using 3:(is(1, "epsa") ? pct(7) : NaN) with linespoints lw 2 pt 9 title "EPSA: classified double (fault 2)", \
     sweep14 using 3:(is(1, "modified-epsa") ? pct(7) : NaN) with linespoints lw 2 dt 2 pt 8 title "Modified-EPSA: classified double", \
     single1 using 3:(is(1, "epsa") ? pct(5) : NaN) with lines lw 1 dt 3 lc rgb "gray40" title "single fault on sensor 1: detected", \
     quotes using 3:(quote("Fig. 7", "epsa", "detected", "at_least")) with points pt 9 ps 2.5 lc rgb "black" title "paper: 100% for F/N >= 5"

set output dir."/fig8_pair14_isolation.png"
set title "Fig. 8: double fault 1-4 (78.43 deg), sensor 1 isolated"
plot sweep14 using 3:(is(1, "epsa") ? pct(11) : NaN) with linespoints lw 2 pt 7 title "EPSA", \
     sweep14 using 3:(is(1, "modified-epsa") ? pct(11) : NaN) with linespoints lw 2 pt 5 title "Modified-EPSA", \
     quotes using 3:(quote("Fig. 8", "epsa", "isolation", "equal")) with points pt 6 ps 2.5 lc rgb "black" title "paper: EPSA", \
     quotes using 3:(quote("Fig. 8", "modified-epsa", "isolation", "equal")) with points pt 4 ps 2.5 lc rgb "black" title "paper: Modified-EPSA"

set output dir."/fig9_pair12_detection.png"
set title "Fig. 9: double fault 1-2 (124.18 deg), detection"
plot sweep12 using 3:(is(1, "epsa") ? pct(5) : NaN) with linespoints lw 2 pt 7 title "1-2 detected (EPSA = Modified-EPSA)", \
     sweep14 using 3:(is(1, "epsa") ? pct(5) : NaN) with linespoints lw 2 dt 2 pt 5 title "1-4 detected, for comparison", \
     quotes using 3:(is(2, "1-2") ? quote("Fig. 9", "epsa", "detected", "equal") : NaN) with points pt 6 ps 2.5 lc rgb "black" title "paper: 1-2", \
     quotes using 3:(is(2, "1-4") ? quote("Fig. 9", "epsa", "detected", "at_least") : NaN) with points pt 9 ps 2.5 lc rgb "black" title "paper: 1-4, 100%"

set output dir."/fig10_pair12_isolation.png"
set title "Fig. 10: double fault 1-2 (124.18 deg), sensor 1 isolated"
plot sweep12 using 3:(is(1, "epsa") ? pct(11) : NaN) with linespoints lw 2 pt 7 title "EPSA", \
     sweep12 using 3:(is(1, "modified-epsa") ? pct(11) : NaN) with linespoints lw 2 pt 5 title "Modified-EPSA", \
     quotes using 3:(quote("Fig. 10", "epsa", "isolation", "equal")) with points pt 6 ps 2.5 lc rgb "black" title "paper: EPSA", \
     quotes using 3:(quote("Fig. 10", "epsa", "isolation", "at_most")) with points pt 11 ps 2.5 lc rgb "black" title "paper: EPSA at most 12%", \
     quotes using 3:(quote("Fig. 10", "modified-epsa", "isolation", "equal")) with points pt 4 ps 2.5 lc rgb "black" title "paper: Modified-EPSA"
