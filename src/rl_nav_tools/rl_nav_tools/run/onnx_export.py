"""A policy's deterministic actor as an ONNX model: observation in, action out.

The graph is built from the policy's own arrays (no torch, no tracing), one operator per
step of NumpyActor.deterministic: the observation normalisation when the policy has
statistics (subtract the mean, divide by sqrt(var + 1e-8), clip), each layer as Gemm with
ReLU or Tanh between, then the action: tanh of the mean (SAC's squashed Gaussian, whose
first act_dim outputs are the mean; TD3 and DDPG), or the mean clipped to [-1, 1] (the
on-policy Gaussian). Input `observation` [batch, obs_dim] float32, output `action`
[batch, act_dim] float32 in the policy's action space (agent_node maps it to v, w:
docs/DEPLOY.md). The model's metadata carries the observation layout (the agent's
ObservationConfig.layout, which a user must build the same way), the algorithm, obs and
action sizes, the version and the updates it was trained with. Opset 17, readable by
ONNX Runtime 1.14 and later, in C++ as in Python.
"""

from __future__ import annotations

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from rl_nav_agent.core.weights import PolicyBundle, check_bundle

OPSET = 17
IR_VERSION = 8
ACTIVATIONS = {'relu': 'Relu', 'tanh': 'Tanh'}


def actor_model(bundle: PolicyBundle) -> onnx.ModelProto:
    """The checked ONNX model of a policy bundle (WeightsError if the bundle is unusable)."""
    spec = check_bundle(bundle)
    inits, nodes = [], []

    def const(name, value):
        inits.append(numpy_helper.from_array(np.asarray(value, np.float32), name))
        return name

    x = 'observation'
    if bundle.obs_mean is not None and len(bundle.obs_mean):
        std = np.sqrt(np.asarray(bundle.obs_var, np.float32) + np.float32(1e-8))
        nodes += [helper.make_node('Sub', [x, const('obs_mean', bundle.obs_mean)], ['centred']),
                  helper.make_node('Div', ['centred', const('obs_std', std)], ['scaled']),
                  helper.make_node('Clip', ['scaled', const('clip_low', -bundle.obs_clip),
                                            const('clip_high', bundle.obs_clip)], ['normed'])]
        x = 'normed'
    layers = len(spec.hidden) + 1
    for i in range(layers):
        w = const(f'w{i}', bundle.tensors[f'net.{2 * i}.weight'])
        b = const(f'b{i}', bundle.tensors[f'net.{2 * i}.bias'])
        out = f'h{i}' if i < layers - 1 else 'net_out'
        nodes.append(helper.make_node('Gemm', [x, w, b], [f'{out}_lin' if i < layers - 1
                                                          else out], transB=1))
        if i < layers - 1:
            nodes.append(helper.make_node(ACTIVATIONS[spec.activation], [f'{out}_lin'],
                                          [out]))
        x = out
    if spec.kind == 'squashed_gaussian':          # the mean: the first act_dim outputs
        inits += [numpy_helper.from_array(np.array(v, np.int64), n) for n, v in
                  (('starts', [0]), ('ends', [spec.act_dim]), ('axes', [1]))]
        nodes.append(helper.make_node('Slice', [x, 'starts', 'ends', 'axes'], ['mean']))
        x = 'mean'
    if spec.kind == 'gaussian':
        nodes.append(helper.make_node('Clip', [x, const('act_low', -1.0),
                                               const('act_high', 1.0)], ['action']))
    else:
        nodes.append(helper.make_node('Tanh', [x], ['action']))
    graph = helper.make_graph(
        nodes, f'rl_nav_{bundle.algorithm}_actor',
        [helper.make_tensor_value_info('observation', TensorProto.FLOAT,
                                       ['batch', spec.obs_dim])],
        [helper.make_tensor_value_info('action', TensorProto.FLOAT, ['batch', spec.act_dim])],
        inits)
    model = helper.make_model(graph, producer_name='rl_nav export_policy',
                              opset_imports=[helper.make_opsetid('', OPSET)])
    model.ir_version = IR_VERSION
    helper.set_model_props(model, {
        'observation_layout': bundle.observation_layout, 'algorithm': bundle.algorithm,
        'observation_dim': str(spec.obs_dim), 'action_dim': str(spec.act_dim),
        'policy_version': str(bundle.version), 'gradient_steps': str(bundle.gradient_steps),
        'action_space': '[-1, 1] per dimension; agent_node: v = (a0 + 1) / 2 * '
                        'max_linear_velocity, w = a1 * max_angular_velocity'})
    onnx.checker.check_model(model, full_check=True)
    return model
