# Draws the work-precision diagram of benchmarks/work_precision's CSV: for the damped, the
# undamped and the stiff (c_phi = 10) run, final-state error against right-hand side
# evaluations (top) and against CPU time (bottom), one line per method.
# gnuplot -e "csv='work_precision.csv'; png='work_precision.png'" benchmarks/work_precision.gp
if (!exists("csv")) csv = 'work_precision.csv'
if (!exists("png")) png = 'work_precision.png'
set terminal pngcairo size 2000,1000 font ",10"
set output png
set datafile separator ","
set logscale xy
set format y "10^{%T}"
set format x "10^{%T}"
set grid
set key top right font ",9"
methods = "softpinch-auto softpinch-rodas4 softpinch-ros34pw2 softpinch-dopri5 softpinch-dop853 softpinch-rk4 odeint-runge_kutta_dopri5 odeint-runge_kutta_fehlberg78 CVODE-Adams CVODE-BDF"
# The rows of one problem and method (problem in column 1, method in 2; ok rows only: 8 = 1).
rows(p, m) = sprintf("< awk -F, '$1 == \"%s\" && $2 == \"%s\" && $8 == 1' '%s'", p, m, csv)
set multiplot layout 2,3
do for [p in "damped undamped stiff"] {
  set title sprintf("%s paper run, 10 s: error vs right-hand sides", p)
  set xlabel "right-hand side evaluations (an exact Jacobian counts 15)"
  set ylabel "final-state error (max_i |Δy_i| / max_t |y_i|)"
  plot for [m in methods] rows(p, m) using ($4 + 15 * $9):7 with linespoints title m noenhanced
}
do for [p in "damped undamped stiff"] {
  set title sprintf("%s paper run, 10 s: error vs CPU time", p)
  set xlabel "CPU time [s]"
  set ylabel "final-state error (max_i |Δy_i| / max_t |y_i|)"
  plot for [m in methods] rows(p, m) using 6:7 with linespoints title m noenhanced
}
unset multiplot
