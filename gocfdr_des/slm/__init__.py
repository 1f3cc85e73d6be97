"""The recovery small language model (paper Sec. IV-D, V-D): dataset, student, training,
constrained decoding, evaluation and the co-simulation strategy that runs it."""
