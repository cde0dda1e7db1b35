rimu-cal(1)

# NAME

rimu-cal - measure the noise of each sensor node from a static recording

# SYNOPSIS

*rimu-cal* _RECORD_ [*--format* auto|candump|csv] [*--base-id* _ID_] [*--nodes* _N_] \
	[*--rate* _HZ_] [*--start-s* _S_] [*--duration-s* _S_] [*--toml* _FILE_] \
	[*--allan* _FILE_] [*--plot* _PNG_] [*--gnuplot* _PROGRAM_]

# DESCRIPTION

*rimu-cal* reads a recording of the sensor nodes at rest and reports, per node, the three
noise terms of the overlapping Allan deviation (IEEE Std 952, 1293), computed for tau from
one sample to a tenth of the record:

- *sigma*: the white noise of one sample at the node rate, m/s^2, from the line of slope
  -1/2 (*N*, the same line at tau 1 s, m/s/sqrt(s));
- *bias instability*: the curve's minimum divided by 0.664, m/s^2, and the tau it is at;
- *rate random walk*: the line of slope +1/2 at tau 3 s, m/s^2/sqrt(s).

A term the record is too short to show (the curve has not turned up, or shows no +1/2 slope)
is printed with *<*: the value is the most this record shows (its curve's last point), not
an estimate. It prints the table, then the *[[node]]*
lines with *sigma_mps2* for *rimud.toml*(5), to paste into the configuration.

_RECORD_ is a candump log (*candump -l*, or *rimud*'s recorder), decoded with the nodes' CAN
identifiers (node _k_ at _base_ + _k_), or a CSV with a header row whose first column is the
time in seconds and whose every other column is one channel (the EuRoC files of
_docs/calibration.md_). Samples are used in the order they arrived; a lost frame shortens
the series.

# OPTIONS

*-h*, *--help*
	Print a summary of the options and exit.

*--format* auto|candump|csv
	The input's format (default auto: a candump log when the first line that is not blank
	or a comment starts with *(*, else CSV).

*--base-id* _ID_
	The CAN identifier base, decimal or 0x-hex (default 0x100; *[can] base_id*).

*--nodes* _N_
	The number of nodes, 4 to 16 (default 7; *[imu] node_count*).

*--rate* _HZ_
	The samples' rate (default: measured from the record's timestamps, per node).

*--start-s* _S_, *--duration-s* _S_
	Use the record from _S_ seconds after its first frame, for the given length (default:
	all of it). A static part of a longer flight is chosen so.

*--toml* _FILE_
	Also write the *[[node]]* sigma lines to _FILE_.

*--allan* _FILE_
	Write the Allan curves: a row per tau, each channel's deviation and its one-sigma error.

*--plot* _PNG_
	Draw the curves (log-log, with error bars) into _PNG_ with *gnuplot*(1).

*--gnuplot* _PROGRAM_
	The gnuplot to run (default *gnuplot*).

# EXIT STATUS

*0*
	Done.

*2*
	A usage error: an unknown option, a value out of range, a base ID that is not an 11-bit
	identifier.

*65*
	The record cannot be used: no frame, a node without samples (the message names it, its
	identifier and the identifiers seen instead), fewer than 100 samples, a malformed CSV
	value (file, line and column), no noise at all.

*66*
	_RECORD_ cannot be opened.

*69*
	gnuplot cannot be run.

*73*
	An output file cannot be written, or gnuplot failed.

# EXAMPLES

	rimu-cal /var/lib/rimud/frames.log --duration-s 600 --toml sigma.toml --plot allan.png

	rimu-cal euroc_V1_03_difficult_fxyz.csv --duration-s 3

# SEE ALSO

*rimud*(8), *rimud.toml*(5), *rimu-sim*(1), *gnuplot*(1)
