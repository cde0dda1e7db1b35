rimu-mc(1)

# NAME

rimu-mc - Monte Carlo experiments of parity-space double-fault detection and isolation

# SYNOPSIS

*rimu-mc* _COMMAND_ [_OPTIONS_]

*rimu-mc* _COMMAND_ *--help*

# DESCRIPTION

*rimu-mc* reproduces the Monte Carlo experiments of Lee, Park, Lee and Kim, "Improvement of
the Double Fault Detection Performance of Extended Parity Space Approach" (seven sensors on
a cone; PSA, EPSA and Modified-EPSA), and runs the online health engine of *rimud*(8) epoch
by epoch. Trials run on every core; a seed gives the same output on any thread count.

# COMMANDS

*table2*
	EPSA's classification of the double faults 1-2 .. 1-7 (the paper's Table 2).

*table3*
	How often each sensor is isolated for the double faults 1-2 .. 1-7 (Table 3).

*sweep* *--pair* _I-J_|_I_
	Detection and isolation rates over an F/N range (Figs. 5 and 7 to 10).

*false-alarm*
	Fault-free trials: how often each method isolates a sensor.

*report* *--template* _FILE_
	The reproduction report: a markdown template with every comparison against the paper
	filled in.

*paper-quotes*
	The values the paper quotes from its figures and text, as CSV.

*online*
	The online health engine epoch by epoch: isolation within a horizon, latency, false
	isolations.

# OPTIONS

*-h*, *--help*
	Print a summary of the commands (after a command: of its options) and exit.

## Settings of table2, table3, sweep and false-alarm

*--paper*
	The reproduction preset: the settings the paper does not print, as the reproduction
	found them.

*--trials* _N_
	Trials per scenario: per pair, per F/N point (default 10000 for the tables, 1000 for the
	sweep).

*--pfa* _P_
	False-alarm probability per parity group, in (0, 1); it sets the chi-square thresholds.

*--t2* _K_
	Modified-EPSA's DSD threshold T2, in sensor sigmas.

*--sigma* _S_
	White noise of every sensor, m/s^2.

*--motion* _S_
	Sigma of the specific-force change between t-1 and t, m/s^2 per axis.

*--misalignment* _MRAD_
	Sigma of each sensor's axis tilt, mrad; the FDI keeps the nominal axes.

*--imu-seed* _N_
	Which misaligned IMU: the seed of the fixed tilts (default 1).

*--signs* *same*|*opposite*|*random*
	Fault signs: the same, opposite (first sensor high, the other low) or random.

*--fn* _F_
	Fault-to-noise ratio F/N (default 10); for *sweep* a range _A:B_ or _A:B:STEP_ (default
	1:10). Not for *false-alarm*.

*--method* *psa*|*epsa*|*modified-epsa*
	The method to run.

*--seed* _N_
	Random seed.

*--threads* _N_
	Worker threads (default: every core). Also for *report*.

*--csv*
	CSV with a header row instead of a table.

## Options of online

*--pair* _I-J_|_I_
	The faulty sensors, from 1: _I-J_ for a double fault, _I_ for a single one (also
	*sweep*'s).

*--fn* _F_
	Fault-to-noise ratio F/N of the step fault.

*--horizon* _H_
	Epochs after the onset within which the faulty set must be isolated (default 50).

*--warmup* _W_
	Healthy epochs before the onset (default 100).

*--healthy*
	Fault-free flights instead: count false isolations.

*--epochs* _N_
	Healthy epochs in all, with *--healthy* (default 10^7).

*--method* *epsa*|*modified-epsa*|*sequential*
	The detector (default: all three).

*--persistence* _K/N_
	The epsa detectors latch a sensor named in _K_ of the last _N_ epochs (default 3/5).

*--margin* _M_
	Sequential detector: the unexplained parity by which the isolated set must beat every
	other (default 13.8).

*--pair-penalty* _P_
	Sequential detector: extra unexplained parity charged to a pair (default 10).

*--manoeuvre* _A_
	Amplitude of a smooth manoeuvre on each axis, m/s^2 (default 0: at rest).

*--bias-walk* _Q_
	Each sensor's bias random walk, m/s^2/sqrt(s) (default 0; rimu-sim's healthy scenarios
	use 2e-4).

*--timing-error* _S_
	The timestamp alignment's timing error, seconds rms per sensor and epoch, times the
	signal's slope: a value error under motion, reported as the reading's alignment sigma
	(default 0).

*--unreported-alignment*
	With *--timing-error*: the readings carry no alignment sigma, so the detector takes the
	error for sensor noise.

*--trials* _N_, *--pfa* _P_, *--t2* _K_, *--sigma* _S_, *--signs* _SIGNS_, *--seed* _N_, *--threads* _N_, *--csv*
	As above (default 1000 fault trials).

## Options of report

*--template* _FILE_
	The markdown template, with *{{placeholders}}*; required.

# EXIT STATUS

*0*
	Success.

*1*
	A run failed after its arguments were accepted.

*2*
	Usage error: an unknown command or option, a value out of range; the message names the
	option and the value.

# EXAMPLES

	rimu-mc table2 --paper

	rimu-mc sweep --pair 1-4 --fn 1:10:0.5 --method modified-epsa --csv

	rimu-mc online --pair 3 --fn 8 --method sequential

# SEE ALSO

*rimud*(8), *rimu-sim*(1)
