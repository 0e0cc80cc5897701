"""Random network distillation in PyTorch, one transition at a time with one Adam step each: the
code a researcher would otherwise write, timed by imrl-bench beside imrl/rnd-v1 (same networks:
target 16-64-32, predictor 16-64-64-32, orthogonal initialisation with gain sqrt(2); whitening by
a running mean and variance clipped to [-5, 5]; Adam at 1e-3). Prints steps per second; prints
nothing when PyTorch is not installed. Usage: rnd_torch.py STEPS"""
import math
import sys
import time

try:
    import torch
except ImportError:
    sys.exit(0)


def network(sizes):
    layers = []
    for i in range(len(sizes) - 1):
        linear = torch.nn.Linear(sizes[i], sizes[i + 1])
        torch.nn.init.orthogonal_(linear.weight, math.sqrt(2))
        torch.nn.init.zeros_(linear.bias)
        layers.append(linear)
        if i < len(sizes) - 2:
            layers.append(torch.nn.ReLU())
    return torch.nn.Sequential(*layers)


def main():
    steps = int(sys.argv[1])
    torch.set_num_threads(1)
    torch.manual_seed(1)
    target = network([16, 64, 32])
    predictor = network([16, 64, 64, 32])
    for p in target.parameters():
        p.requires_grad_(False)
    adam = torch.optim.Adam(predictor.parameters(), lr=1e-3)
    observations = torch.rand(steps, 16) * 2 - 1
    mean = torch.zeros(16)
    var = torch.ones(16)
    count = 1e-4
    start = time.perf_counter()
    for i in range(steps):
        x = observations[i : i + 1]
        z = ((x - mean) / torch.sqrt(var + 1e-8)).clamp(-5, 5)
        error = ((predictor(z) - target(z)) ** 2).mean()
        adam.zero_grad()
        error.backward()
        adam.step()
        # The running statistics (RunningMeanStd's parallel update with a batch of one).
        delta = x[0] - mean
        total = count + 1
        mean = mean + delta / total
        var = (var * count + delta * delta * count / total) / total
        count = total
    print(steps / (time.perf_counter() - start))


if __name__ == "__main__":
    main()
