"""Phase 1: convolutional VAE on 96 x 96 snapshots with a head predicting the object characteristics.

Sizes follow the authors' public phase-1 code: conv 3-16-32-64-128 (kernel 4, stride 2, padding 1,
96 -> 6), fully connected 4608-1024-128-15 with batch norm, the last layer a 15-unit sigmoid layer;
mean and log-variance heads give a 15-d latent; the prediction head reads the sigmoid layer.
"""

from __future__ import annotations

import torch
from torch import nn

N_TARGETS = 5


def _conv(c_in: int, c_out: int) -> list[nn.Module]:
    return [nn.Conv2d(c_in, c_out, 4, 2, 1), nn.BatchNorm2d(c_out), nn.ReLU()]


def _deconv(c_in: int, c_out: int, last: bool = False) -> list[nn.Module]:
    layers: list[nn.Module] = [nn.ConvTranspose2d(c_in, c_out, 4, 2, 1)]
    return layers + ([nn.ReLU()] if last else [nn.BatchNorm2d(c_out), nn.ReLU()])


class VisionVAE(nn.Module):
    def __init__(self, image_size: int = 96, channels=(16, 32, 64, 128), hidden=(1024, 128), latent_dim: int = 15):
        super().__init__()
        if image_size % 16:
            raise ValueError(f"image size {image_size} must be a multiple of 16 (four stride-2 convolutions)")
        self.grid = image_size // 16
        self.channels = channels
        flat = channels[-1] * self.grid**2
        c = (3, *channels)
        self.conv = nn.Sequential(*[m for i in range(4) for m in _conv(c[i], c[i + 1])])
        self.fc1 = nn.Linear(flat, hidden[0])
        self.fc2 = nn.Linear(hidden[0], hidden[1])
        self.fc3 = nn.Linear(hidden[1], latent_dim)  # into the 15-unit sigmoid layer
        self.bn1, self.bn2, self.bn3 = nn.BatchNorm1d(hidden[0]), nn.BatchNorm1d(hidden[1]), nn.BatchNorm1d(latent_dim)
        self.mean = nn.Linear(latent_dim, latent_dim)
        self.logvar = nn.Linear(latent_dim, latent_dim)
        self.head = nn.Linear(latent_dim, N_TARGETS)
        self.decode_fc = nn.Sequential(
            nn.Linear(latent_dim, hidden[1]),
            nn.BatchNorm1d(hidden[1]),
            nn.ReLU(),
            nn.Linear(hidden[1], hidden[0]),
            nn.BatchNorm1d(hidden[0]),
            nn.ReLU(),
            nn.Linear(hidden[0], flat),
            nn.BatchNorm1d(flat),
            nn.ReLU(),
        )
        r = tuple(reversed(c))
        self.deconv = nn.Sequential(*[m for i in range(4) for m in _deconv(r[i], r[i + 1], last=i == 3)])

    def features(self, images: torch.Tensor) -> torch.Tensor:
        """The 15-unit sigmoid layer: the visual latent that phase 2 is aligned with."""
        h = self.conv(images).flatten(1)
        h = torch.relu(self.bn1(self.fc1(h)))
        h = torch.relu(self.bn2(self.fc2(h)))
        return torch.sigmoid(self.bn3(self.fc3(h)))

    def forward(self, images: torch.Tensor, sample: bool = True):
        s = self.features(images)
        mean, logvar = self.mean(s), self.logvar(s)
        z = mean + torch.randn_like(mean) * torch.exp(0.5 * logvar) if sample else mean
        recon = self.deconv(self.decode_fc(z).view(-1, self.channels[-1], self.grid, self.grid))
        prediction = torch.sigmoid(self.head(s))
        return {"features": s, "mean": mean, "logvar": logvar, "reconstruction": recon, "prediction": prediction}


def vae_loss(out: dict, images: torch.Tensor, targets: torch.Tensor, alpha: float, beta: float) -> dict:
    """L = alpha * KL + beta * reconstruction MSE + prediction error (sum over outputs, mean over N)."""
    kl = (-0.5 * (1 + out["logvar"] - out["mean"] ** 2 - out["logvar"].exp()).sum(1)).mean()
    reconstruction = ((out["reconstruction"] - images) ** 2).mean()
    prediction = ((out["prediction"] - targets) ** 2).sum(1).mean()
    total = alpha * kl + beta * reconstruction + prediction
    return {"loss": total, "kl": kl, "reconstruction": reconstruction, "prediction": prediction}
