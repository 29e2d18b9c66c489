"""Writes the plain-XML sources of the checked-in roundabout test net (run from this folder)."""
import math

R = 25.0      # ring radius, m
ARM = 150.0   # arm length, m
names = ['e', 'n', 'w', 's']
angles = [0.0, 90.0, 180.0, 270.0]
nodes, edges, ring = [], [], []
for nm, a in zip(names, angles):
    t = math.radians(a)
    nodes.append((f"r{nm}", R * math.cos(t), R * math.sin(t)))
    nodes.append((f"o{nm}", (R + ARM) * math.cos(t), (R + ARM) * math.sin(t)))
for i, (nm, a) in enumerate(zip(names, angles)):
    nxt = names[(i + 1) % 4]
    a0 = math.radians(a)
    a1 = math.radians(a + 90.0)
    pts = [f"{R * math.cos(a0 + (a1 - a0) * k / 8):.3f},{R * math.sin(a0 + (a1 - a0) * k / 8):.3f}"
           for k in range(0, 9)]
    edges.append((f"ring_{nm}{nxt}", f"r{nm}", f"r{nxt}", " ".join(pts)))
    ring.append(f"ring_{nm}{nxt}")
    edges.append((f"in_{nm}", f"o{nm}", f"r{nm}", None))
    edges.append((f"out_{nm}", f"r{nm}", f"o{nm}", None))
with open("roundabout.nod.xml", "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<!-- Four-arm roundabout: ring radius 25 m, 2 lanes everywhere, 150 m arms. -->\n<nodes>\n')
    for n in nodes:
        f.write(f'  <node id="{n[0]}" x="{n[1]:.3f}" y="{n[2]:.3f}" type="priority"/>\n')
    f.write('</nodes>\n')
with open("roundabout.edg.xml", "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n<edges>\n')
    for e in edges:
        shape = f' shape="{e[3]}"' if e[3] else ''
        f.write(f'  <edge id="{e[0]}" from="{e[1]}" to="{e[2]}" numLanes="2" speed="13.89" width="3.5"{shape}/>\n')
    f.write(f'  <roundabout edges="{" ".join(ring)}"/>\n</edges>\n')
