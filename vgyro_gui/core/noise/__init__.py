"""IEEE Std 952 noise terms: their definitions and units (:mod:`.terms`), the joint and range fits
on the Allan variance (:mod:`.fit`), and the tau ranges where each term's slope holds
(:mod:`.segments`, with the one tau-range type :class:`~.segments.TauRange`)."""
