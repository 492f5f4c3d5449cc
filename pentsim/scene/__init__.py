"""The article's mixed-rendering demo as an animated scene: `pentsim scene`.

"A full-screen scene is rendered by two threads. The hardware thread uses a traditional
rendering pipeline for the majority of the scene; the software thread renders a
high-quality, small object using procedural textures. The outputs of both threads are
combined to produce a single frame" (the article's closing section). Here:

* `geometry` (numpy): the camera, the rotating object and its triangles cut into spans
  with their float set-up: what both the asm driver and the twin draw;
* `hardware` (numpy): the floor and the sky, standing in for the 3-D card; its cost is
  not the CPU's and is not counted;
* `software`: the span driver over `asm/kernels/scene.asm` on the simulator, the software
  thread, whose clocks are the frame budget;
* `budget`: clocks per frame on the P55C model, fps at 233 MHz, budget shares, the
  breakdown by routine and the article's additive rule;
* `command` (`pentsim scene`) and `chart` (`pentsim chart scene`).

The numpy twin of the whole frame is `pentsim.reference.scene`. This `__init__` imports
nothing, so the twin can import `geometry` without loading the simulator.
"""
