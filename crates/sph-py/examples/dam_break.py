"""A first run: the dam break of SPlisHSPlasH's benchmark at low resolution, one second of it,
with a frame saved every 0.25 s and the diagnostics printed.

    pip install ./crates/sph-py
    python crates/sph-py/examples/dam_break.py
"""

import sphfluid

scene = sphfluid.Scene.dam_break(particles=8000)
print(scene)
sim = sphfluid.Simulation(scene)
renderer = sphfluid.Renderer(640, 360)
print("drawing on", renderer.adapter)

for frame in range(1, 5):
    sim.advance_to(0.25 * frame)
    d = sim.diagnostics
    print(f"t = {sim.time:.2f} s: {d['steps']} steps, max speed {d['max_speed']:.2f} m/s, "
          f"density error {100 * d['mean_density_error']:.2f} %")
    image = renderer.render(sim, colour_by="speed", value_range=(0.0, 3.0))
    sphfluid.save_png(image, f"dam_break_{frame}.png")

vertices, faces = sphfluid.surface(sim)
print(f"wrote dam_break_1..4.png; the final surface has {len(faces)} triangles")
