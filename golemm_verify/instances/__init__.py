"""The worlds the checks run on: the named catalogue (:mod:`.named`, with the counterexamples pinned under
``pinned/``) and the Hypothesis strategies that draw the rest (:mod:`.strategies`)."""
