# One named float32 tensor, as raw values (never a pickle).
# Used inside PolicyWeights; the receiver checks shape against its own network.

string name        # parameter name, e.g. "actor.net.0.weight" (torch state_dict key)
uint32[] shape     # dimensions, outermost first; product(shape) == len(data); [] = scalar
float32[] data     # values in row-major (C) order
