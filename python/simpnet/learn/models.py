"""The four samplers as torch modules: SIMPNet, RelaxedFK-SIMPNet, MPNet, KG-Planner.

Every model has the sampler contract's signature (docs/sampler_contract.md)::

    forward(node_features [B, dof, F] f32, q [B, dof] f32, q_target [B, dof] f32,
            obstacles [B, n_obs, 6] f32, obstacle_mask [B, n_obs] bool) -> [B, dof] f32

and returns the proposed next configuration in radians (atan2 of its (sin, cos) head, so in
[-pi, pi]). ``sincos`` (same inputs) returns the raw (B, dof, 2) head the loss reads. Inputs are
z-scored inside the model with statistics of the training split held as buffers
(``set_normalisation``); padded boxes (mask False) are zeroed after normalisation. All models
are ``torch.jit.script``-able. No BatchNorm anywhere: samplers run in training mode (dropout on)
with any batch size, as small as 1.
"""

from __future__ import annotations

import math
from typing import List, Mapping

import torch
from torch import Tensor, nn

from simpnet.learn.config import ModelConfig
from simpnet.planners import REGISTRY
from simpnet.learn.features import feature_count


def mlp(d_in: int, hidden: tuple[int, ...] | list[int], d_out: int, dropout: float,
        last_dropout: bool = True) -> nn.Sequential:
    """Linear layers d_in -> hidden... -> d_out; PReLU then Dropout after each hidden layer (the
    last hidden layer without Dropout when ``last_dropout`` is false: then a Linear follows its
    PReLU directly in the Sequential, which is how the native engine reads it)."""
    layers: list[nn.Module] = []
    width = d_in
    for k, h in enumerate(hidden):
        layers += [nn.Linear(width, h), nn.PReLU()]
        if last_dropout or k + 1 < len(hidden):
            layers.append(nn.Dropout(dropout))
        width = h
    layers.append(nn.Linear(width, d_out))
    return nn.Sequential(*layers)


class SamplerBase(nn.Module):
    """Shared normalisation buffers and the (sin, cos) -> radians step."""

    def __init__(self, dof: int, n_features: int, max_obstacles: int):
        super().__init__()
        self.dof = dof
        self.n_features = n_features
        #: Box slots the module expects (0 = any count, padding rows masked).
        self.max_obstacles = max_obstacles
        self.register_buffer("node_mean", torch.zeros(dof, n_features))
        self.register_buffer("node_std", torch.ones(dof, n_features))
        self.register_buffer("box_mean", torch.zeros(6))
        self.register_buffer("box_std", torch.ones(6))
        self.register_buffer("corner_mean", torch.zeros(3))
        self.register_buffer("corner_std", torch.ones(3))

    @torch.jit.ignore
    def set_normalisation(self, stats: Mapping[str, Tensor]) -> None:
        """Copy z-score statistics (buffer name -> tensor) into the buffers."""
        for name, value in stats.items():
            buf = getattr(self, name)
            if buf.shape != value.shape:
                raise ValueError(f"stats[{name!r}]: expected shape {tuple(buf.shape)}, got {tuple(value.shape)}")
            buf.copy_(value.to(buf.dtype))

    def normalised_boxes(self, obstacles: Tensor, obstacle_mask: Tensor) -> Tensor:
        boxes = (obstacles - self.box_mean) / self.box_std
        return boxes * obstacle_mask.unsqueeze(-1).to(boxes.dtype)

    def check_inputs(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                     obstacle_mask: Tensor) -> None:
        b = q.size(0)
        if q.dim() != 2 or q.size(1) != self.dof or q_target.shape != q.shape:
            raise ValueError("q, q_target: expected shape [B, dof] with dof = " + str(self.dof))
        if node_features.dim() != 3 or node_features.size(0) != b or node_features.size(1) != self.dof \
                or node_features.size(2) != self.n_features:
            raise ValueError("node_features: expected shape [B, dof, F] with F = " + str(self.n_features))
        if obstacles.dim() != 3 or obstacles.size(0) != b or obstacles.size(2) != 6:
            raise ValueError("obstacles: expected shape [B, n_obs, 6]")
        if obstacle_mask.dim() != 2 or obstacle_mask.size(0) != b or obstacle_mask.size(1) != obstacles.size(1):
            raise ValueError("obstacle_mask: expected shape [B, n_obs]")

    def sincos(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
               obstacle_mask: Tensor) -> Tensor:
        raise NotImplementedError("sincos")

    def forward(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
                obstacle_mask: Tensor) -> Tensor:
        out = self.sincos(node_features, q, q_target, obstacles, obstacle_mask)
        return torch.atan2(out[:, :, 0], out[:, :, 1])


class ConcatObstacleEncoder(nn.Module):
    """The paper's workspace MLP: all max_obstacles boxes concatenated (zero padded) -> n_tokens
    tokens of width d_token (one vector of width n_tokens * d_token, reshaped)."""

    def __init__(self, max_obstacles: int, n_tokens: int, d_token: int, hidden: tuple[int, ...], dropout: float):
        super().__init__()
        if max_obstacles < 1:
            raise ValueError("max_obstacles: the concat encoder needs a fixed box count >= 1")
        self.max_obstacles = max_obstacles
        self.n_tokens = n_tokens
        self.d_token = d_token
        self.net = mlp(6 * max_obstacles, hidden, n_tokens * d_token, dropout)

    def forward(self, boxes: Tensor) -> Tensor:
        """boxes (B, n_obs, 6) normalised, padding zero -> (B, n_tokens, d_token)."""
        n = boxes.size(1)
        if n > self.max_obstacles:
            raise ValueError("obstacles: this model reads at most " + str(self.max_obstacles) + " boxes, got "
                             + str(n))
        if n < self.max_obstacles:
            boxes = torch.cat([boxes, boxes.new_zeros(boxes.size(0), self.max_obstacles - n, 6)], dim=1)
        return self.net(boxes.reshape(boxes.size(0), -1)).reshape(boxes.size(0), self.n_tokens, self.d_token)


class TokenObstacleEncoder(nn.Module):
    """One shared MLP per box -> (B, n_obs, d_token) box tokens (any n_obs; the mask says which count)."""

    def __init__(self, d_token: int, hidden: tuple[int, ...], dropout: float):
        super().__init__()
        self.net = mlp(6, hidden, d_token, dropout)

    def forward(self, boxes: Tensor) -> Tensor:
        return self.net(boxes)


class CrossAttention(nn.Module):
    """Per-sample attention from node tokens to obstacle tokens, residual, LayerNorm."""

    def __init__(self, d: int):
        super().__init__()
        self.query = nn.Linear(d, d)
        self.key = nn.Linear(d, d)
        self.value = nn.Linear(d, d)
        self.norm = nn.LayerNorm(d)
        self.scale = 1.0 / math.sqrt(d)

    def forward(self, nodes: Tensor, tokens: Tensor, token_mask: Tensor) -> Tensor:
        """nodes (B, dof, d), tokens (B, n, d), token_mask (B, n) bool -> (B, dof, d)."""
        scores = torch.bmm(self.query(nodes), self.key(tokens).transpose(1, 2)) * self.scale
        mask = token_mask.unsqueeze(1)
        # A large negative rather than -inf: a sample with no real box gets uniform weights,
        # which the mask multiplication then zeroes (no NaN).
        attn = torch.softmax(scores.masked_fill(~mask, -1e9), dim=-1) * mask.to(scores.dtype)
        return self.norm(nodes + torch.bmm(attn, self.value(tokens)))


def edge_pairs(f: Tensor) -> Tensor:
    """(B, dof, d) nodes -> (B, dof, 3, 2d): [f_i, f_j] for j in i-1, i, i+1 (rolled; the ends'
    missing neighbours are masked by the edge mask)."""
    neighbours = torch.stack([torch.roll(f, 1, dims=1), f, torch.roll(f, -1, dims=1)], dim=2)
    return torch.cat([f.unsqueeze(2).expand_as(neighbours), neighbours], dim=-1)


def update_input(f: Tensor, messages: Tensor, edge_mask: Tensor) -> Tensor:
    """[f_i, sum_j e_ij m_ij]: phi_v's input from the nodes and their (B, dof, 3, d) messages."""
    return torch.cat([f, (messages * edge_mask.unsqueeze(-1)).sum(dim=2)], dim=-1)


class MessageLayer(nn.Module):
    """A message-passing layer after SIMPNet's first (ModelConfig.mp_layers > 1): its own phi_e
    and phi_v, the first layer's rule."""

    def __init__(self, config: ModelConfig):
        super().__init__()
        d = config.d_node
        self.phi_e = mlp(2 * d, config.edge_hidden, d, config.dropout)
        self.phi_v = mlp(2 * d, config.update_hidden, d, config.dropout)

    def forward(self, f: Tensor, edge_mask: Tensor) -> Tensor:
        return self.phi_v(update_input(f, self.phi_e(edge_pairs(f)), edge_mask))


class SIMPNet(SamplerBase):
    """SIMPNet (and RelaxedFK-SIMPNet, by its node features): per-node MLP + joint embedding,
    cross-attention to the obstacle tokens, message passing over the kinematic chain (sum over
    neighbours i-1, i, i+1; one layer as the paper, ``config.mp_layers`` in all), per-node
    (sin, cos) head. The first layer's MLPs are ``phi_e`` and ``phi_v``; further layers are
    ``message_layers``."""

    def __init__(self, config: ModelConfig, dof: int, max_obstacles: int):
        n_features = feature_count(config.feature_kind)
        tokens_encoder = config.obstacle_encoder == "tokens"
        super().__init__(dof, n_features, 0 if tokens_encoder else max_obstacles)
        self.tokens_encoder = tokens_encoder
        d = config.d_node
        self.node_mlp = mlp(n_features, config.node_hidden, d, config.dropout)
        self.joint_embedding = nn.Parameter(torch.randn(dof, d) * 0.1)
        if self.tokens_encoder:
            self.encoder = TokenObstacleEncoder(d, config.token_hidden, config.dropout)
        else:
            self.encoder = ConcatObstacleEncoder(max_obstacles, dof, d, config.concat_hidden, config.dropout)
        self.attention = CrossAttention(d)
        self.phi_e = mlp(2 * d, config.edge_hidden, d, config.dropout)
        self.phi_v = mlp(2 * d, config.update_hidden, d, config.dropout)
        self.message_layers = nn.ModuleList([MessageLayer(config) for _ in range(config.mp_layers - 1)])
        self.head = mlp(d, config.head_hidden, 2, config.dropout)
        # Neighbour slots per node: previous joint, itself, next joint (1 = the edge exists).
        edges = torch.ones(dof, 3)
        edges[0, 0] = 0.0
        edges[dof - 1, 2] = 0.0
        self.register_buffer("edge_mask", edges)

    def sincos(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
               obstacle_mask: Tensor) -> Tensor:
        self.check_inputs(node_features, q, q_target, obstacles, obstacle_mask)
        x = (node_features - self.node_mean) / self.node_std
        f = self.node_mlp(x) + self.joint_embedding                        # (B, dof, d)
        boxes = self.normalised_boxes(obstacles, obstacle_mask)
        tokens = self.encoder(boxes)
        if self.tokens_encoder:
            token_mask = obstacle_mask
        else:
            token_mask = torch.ones(tokens.shape[:2], dtype=torch.bool, device=tokens.device)
        f = self.attention(f, tokens, token_mask)
        # Message passing: m_ij = phi_e([f_i, f_j]) for j in {i-1, i, i+1}, summed where the edge exists.
        f = self.phi_v(update_input(f, self.phi_e(edge_pairs(f)), self.edge_mask))
        for layer in self.message_layers:
            f = layer(f, self.edge_mask)
        return self.head(f)                                               # (B, dof, 2)


class MPNet(SamplerBase):
    """MPNet: a deep PReLU + dropout MLP on [concat workspace encoding, sin/cos q, sin/cos q_target].
    As the MPNet authors' PNet, its last hidden layer carries no dropout (SPEC section 4), unless
    ``config.mpnet_last_dropout`` (the networks shipped before that fix)."""

    def __init__(self, config: ModelConfig, dof: int, max_obstacles: int):
        super().__init__(dof, 0, max_obstacles)
        self.encoder = ConcatObstacleEncoder(max_obstacles, dof, config.d_node, config.concat_hidden, config.dropout)
        self.net = mlp(dof * config.d_node + 4 * dof, config.mpnet_widths, 2 * dof, config.dropout,
                       last_dropout=config.mpnet_last_dropout)

    def sincos(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
               obstacle_mask: Tensor) -> Tensor:
        self.check_inputs(node_features, q, q_target, obstacles, obstacle_mask)
        b = q.size(0)
        encoding = self.encoder(self.normalised_boxes(obstacles, obstacle_mask)).reshape(b, -1)
        x = torch.cat([encoding, torch.sin(q), torch.cos(q), torch.sin(q_target), torch.cos(q_target)], dim=1)
        return self.net(x).reshape(b, self.dof, 2)


class KGPlanner(SamplerBase):
    """KG-Planner: one graph per sample (joint nodes [sin q, cos q, 0], goal nodes
    [sin g, cos g, 0], 4 top-face corner nodes per real box), dense normalised adjacency
    D^-1/2 (A + I) D^-1/2, kg_layers GCN layers with ReLU + dropout, masked mean pooling,
    linear head to (sin, cos) per joint."""

    def __init__(self, config: ModelConfig, dof: int, max_obstacles: int):
        super().__init__(dof, 0, 0)
        self.dropout = nn.Dropout(config.dropout)
        widths = [3] + [config.kg_width] * config.kg_layers
        self.layers = nn.ModuleList([nn.Linear(widths[i], widths[i + 1]) for i in range(config.kg_layers)])
        self.head = nn.Linear(config.kg_width, 2 * dof)
        # Fixed part of A + I over the 2*dof joint and goal nodes: joints chained both ways,
        # every goal node joined to every joint, self loops.
        static = torch.eye(2 * dof)
        for i in range(dof - 1):
            static[i, i + 1] = static[i + 1, i] = 1.0
        static[:dof, dof:] = 1.0
        static[dof:, :dof] = 1.0
        self.register_buffer("static_adjacency", static)
        # Top-face corner offsets, in units of the box's (L, W, H).
        self.register_buffer("corner_offsets", torch.tensor(
            [[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.5, 0.5, 0.5], [-0.5, 0.5, 0.5]]))

    def sincos(self, node_features: Tensor, q: Tensor, q_target: Tensor, obstacles: Tensor,
               obstacle_mask: Tensor) -> Tensor:
        self.check_inputs(node_features, q, q_target, obstacles, obstacle_mask)
        b, dof, n = q.size(0), self.dof, obstacles.size(1)
        zeros = q.new_zeros(b, dof, 1)
        joints = torch.cat([torch.sin(q).unsqueeze(-1), torch.cos(q).unsqueeze(-1), zeros], dim=-1)
        goals = torch.cat([torch.sin(q_target).unsqueeze(-1), torch.cos(q_target).unsqueeze(-1), zeros], dim=-1)
        corners = obstacles.unsqueeze(2)[:, :, :, :3] + obstacles.unsqueeze(2)[:, :, :, 3:] * self.corner_offsets
        corners = (corners.reshape(b, 4 * n, 3) - self.corner_mean) / self.corner_std
        corner_mask = obstacle_mask.unsqueeze(-1).expand(b, n, 4).reshape(b, 4 * n).to(q.dtype)
        corners = corners * corner_mask.unsqueeze(-1)
        h = torch.cat([joints, goals, corners], dim=1)                     # (B, N, 3)
        # A + I: the static block, corners joined to every joint (both ways), corner self loops.
        joint_corner = corner_mask.unsqueeze(1).expand(b, dof, 4 * n)
        top = torch.cat([self.static_adjacency.unsqueeze(0).expand(b, 2 * dof, 2 * dof),
                         torch.cat([joint_corner, joint_corner.new_zeros(b, dof, 4 * n)], dim=1)], dim=2)
        bottom = torch.cat([joint_corner.transpose(1, 2), joint_corner.new_zeros(b, 4 * n, dof),
                            torch.diag_embed(corner_mask)], dim=2)
        a = torch.cat([top, bottom], dim=1)                                # (B, N, N)
        degree = a.sum(dim=-1)
        inv_sqrt = torch.where(degree > 0, degree.clamp(min=1e-12).rsqrt(), torch.zeros_like(degree))
        a_hat = inv_sqrt.unsqueeze(-1) * a * inv_sqrt.unsqueeze(1)
        for layer in self.layers:
            h = self.dropout(torch.relu(torch.bmm(a_hat, layer(h))))
        node_mask = torch.cat([q.new_ones(b, 2 * dof), corner_mask], dim=1).unsqueeze(-1)
        pooled = (h * node_mask).sum(dim=1) / node_mask.sum(dim=1)
        return self.head(pooled).reshape(b, dof, 2)


#: Network classes by name: simpnet.planners.REGISTRY names each neural planner's model_class.
MODEL_CLASSES = {cls.__name__: cls for cls in (SIMPNet, MPNet, KGPlanner)}


def build_model(config: ModelConfig, dof: int, max_obstacles: int) -> SamplerBase:
    """The model of ``config.kind`` for a ``dof``-joint robot; ``max_obstacles`` is the concat
    encoder's box count (ignored by the tokens encoder and KG-Planner)."""
    if dof < 1:
        raise ValueError(f"dof: expected >= 1, got {dof}")
    if config.max_obstacles:
        max_obstacles = config.max_obstacles
    return MODEL_CLASSES[REGISTRY[config.kind].model_class](config, dof, max_obstacles)


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def box_corners(boxes: Tensor) -> Tensor:
    """(..., 6) boxes -> (..., 4, 3) top-face corners, the KG-Planner's obstacle nodes."""
    offsets = torch.tensor([[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.5, 0.5, 0.5], [-0.5, 0.5, 0.5]],
                           dtype=boxes.dtype)
    return boxes[..., None, :3] + boxes[..., None, 3:] * offsets


__all__: List[str] = ["SIMPNet", "MessageLayer", "MPNet", "KGPlanner", "SamplerBase", "build_model", "mlp",
                      "parameter_count", "box_corners", "MODEL_CLASSES"]
