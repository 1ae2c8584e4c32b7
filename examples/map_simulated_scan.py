"""Simulate the paper's close-front scan, map it in one call, save the scan and the model."""

import fuzzyterrain as ft
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan

# A 1° pitch step keeps this example fast; the paper's scans (and the CLI's demo) use 0.278°.
config = SimulationConfig(scene="close-front", seed=0, scanner=ScannerConfig(dpsi_deg=1.0))
scan, truth = simulate_scan(config)  # RangeScan and the simulator's ground truth
ft.write_scan("scan.npz", scan)

# The paper's setting (least squares in the 10 m box); ft.MapConfig() is the robust default.
result = ft.build_map(scan, ft.MapConfig.paper(k=7, r=1.3, p=0.5))
summary = result.summary()
print(f"{summary['rule_grid']} rules, {summary['parameters']} parameters")
print(f"{summary['training_points']} training points of {summary['raw_points_in_universe']}")
print(f"RMSE {summary['rmse_m']:.4f} m against all raw points in the universe")
print(f"total time {summary['total_time_s'] * 1e3:.1f} ms")

ft.save_map("map.json", result.map)
print("wrote scan.npz, map.json")
