# Explains the accuracy table of tests/sim/accuracy/evaluate.py's "table" mode for
# a first-time reader (scripts/demo.sh pipes it through this): what each line
# means, and whether the figure is good or bad. The lines themselves pass
# through unchanged, so that they can be compared with docs/accuracy.md's.

function num(s) { gsub(/[^0-9.eE+-]/, "", s); return s + 0 }

# the pipeline line
NR == 1 {
	print
	print "  (each sample: one set of estimate frames, compared with the simulator's truth"
	print "  at its time stamp; gripd was configured as a user would for this car, not"
	print "  with the truth's parameters)"
	next
}

# the RMSE table: a column that says how far from the paper's figure
/^\| RMSE on / {
	print "Root-mean-square error of each estimate against the truth, after the first"
	print "second (the filter's start-up). Lower is better; the paper's column is its"
	print "Table I (the same manoeuvre, on its own car)."
	print $0 " gripd against the paper |"
	intable = 1
	next
}
intable && /^\| --- / { print $0 " --- |"; next }
intable && /^\|/ {
	n = split($0, c, "|")
	g = num(c[3]); pp = num(c[4])
	if (g > 0 && pp > 0)
		v = (g <= pp) ? sprintf("%.1f times smaller: better", pp / g) : sprintf("%.1f times larger: worse", g / pp)
	else
		v = "-"
	print $0 " " v " |"
	next
}
intable { intable = 0 }

/^μ RMSE from the start of lateral excitation/ {
	print
	v = $NF + 0
	print "  μ can only be seen once the tyres work hard (the car turns); before that it"
	print "  is the prior. This is μ's error from then on: its target is 0.07."
	if (v <= 0.07) {
		print "  Good: within the target."
	} else {
		print "  Not good: at 60 % of the grip the tyre forces fit μ 0.8 as well as the truth's"
		print "  1.0, so gripd keeps μ near its prior and does not declare it observable (the"
		print "  status bit stays clear): a consumer is not misled. docs/accuracy.md."
	}
	next
}

/^time-averaged NIS / {
	print
	nis = $3 + 0
	match($0, /\[[0-9.]+, [0-9.]+\]/)
	band = substr($0, RSTART + 1, RLENGTH - 2)
	split(band, b, /, /)
	lo = b[1] + 0; hi = b[2] + 0
	print "  NIS: each step's measurement residual weighed by the filter's own predicted"
	print "  uncertainty, averaged over the run. A filter whose uncertainty matches its"
	print "  errors lands inside the 95 % band around the number of measurements (3)."
	if (nis < lo) {
		print "  Below the band: pessimistic. The filter thinks its errors larger than they are,"
		print "  so its ±2σ bands are wider than needed: safe, not sharp. Above would be bad."
	} else if (nis > hi) {
		print "  Above the band: overconfident. Its errors are larger than it thinks: bad, its"
		print "  ±2σ bands cannot be trusted."
	} else {
		print "  Inside the band: good, the filter's stated uncertainty is what its errors are."
	}
	next
}

# the scenario's targets: "what  measured  met|missed"
/ (met|missed)$/ {
	if (!targets) {
		print ""
		print "The accuracy targets of this scenario (met is good, missed is bad):"
		printf "%-58s %-36s %s\n", "target", "measured", "verdict"
		targets = 1
	}
	print
	if ($NF == "met") met++; else { missed++; if (missed_list != "") missed_list = missed_list "; "; missed_list = missed_list substr($0, 1, 58) }
	next
}

{ print }

END {
	if (targets) {
		gsub(/ +;/, ";", missed_list); sub(/ +$/, "", missed_list)
		printf "\n%d of %d targets met.\n", met, met + missed
		if (missed)
			printf "Missed: %s.\n", missed_list
	}
}
