"""IEEE Std 952 noise terms: their definitions and units (:mod:`.terms`), the joint fit (:mod:`.fit`;
its model with the sensor's output-filter tail and its result in :mod:`.joint_model`) and the range
fit (:mod:`.range_fit`) on the Allan variance, whether a model describes the curve and the sensor's
bandwidth (:mod:`.quality`), and the tau ranges where each term's slope holds (:mod:`.segments`,
with the one tau-range type :class:`~.segments.TauRange`)."""
