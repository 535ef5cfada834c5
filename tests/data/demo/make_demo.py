#!/usr/bin/env python3
"""Writes the demo dataset beside this file: three scenes in the published
test layout (<scene>/img_<n>_<t>.xml, labelImg-style Pascal VOC, one of them
handheld) and pred.json, detector-like predictions with string image keys
(jittered boxes, a few badly placed ones, some false positives)."""
import json, os, random

os.chdir(os.path.dirname(os.path.abspath(__file__)))
random.seed(2022)
scenes = {"granadaallee1": 1632732000000, "hirtenweg1": 1632740000000,
          "zinkmatttenstr1_handheld": 1632750000000}
preds = []
for scene, t0 in scenes.items():
    os.makedirs(f"voc/{scene}", exist_ok=True)
    for k in range(5):
        n = random.randint(0, 3000)
        stamp = t0 + n * 200
        name = f"img_{n:05d}_{stamp}"
        objs = []
        for _ in range(random.choice([0, 1, 1, 2])):
            w = random.randint(80, 320); h = int(w * random.uniform(0.35, 0.6))
            x = random.randint(0, 1199 - w); y = random.randint(150, 399 - h)
            objs.append((x, y, x + w, y + h))
        xml = ["<annotation>", "\t<folder>%s</folder>" % scene, "\t<filename>%s.jpg</filename>" % name,
               "\t<path>/data/test/%s/%s.jpg</path>" % (scene, name),
               "\t<source>", "\t\t<database>Unknown</database>", "\t</source>",
               "\t<size>", "\t\t<width>1200</width>", "\t\t<height>400</height>", "\t\t<depth>3</depth>", "\t</size>",
               "\t<segmented>0</segmented>"]
        for (x0, y0, x1, y1) in objs:
            xml += ["\t<object>", "\t\t<name>vehicle</name>", "\t\t<pose>Unspecified</pose>",
                    "\t\t<truncated>0</truncated>", "\t\t<difficult>0</difficult>", "\t\t<bndbox>",
                    f"\t\t\t<xmin>{x0}</xmin>", f"\t\t\t<ymin>{y0}</ymin>", f"\t\t\t<xmax>{x1}</xmax>",
                    f"\t\t\t<ymax>{y1}</ymax>", "\t\t</bndbox>", "\t</object>"]
            j = 4 if random.random() < 0.7 else 40
            preds.append({"image_id": f"{scene}/{name}", "category_id": 1,
                          "bbox": [round(x0 + random.gauss(0, j), 2), round(y0 + random.gauss(0, j), 2),
                                   round(x1 - x0 + random.gauss(0, j), 2), round(y1 - y0 + random.gauss(0, j / 2), 2)],
                          "score": round(random.uniform(0.4, 0.99), 3)})
        if random.random() < 0.5:
            preds.append({"image_id": f"{scene}/{name}", "category_id": 1,
                          "bbox": [random.randint(0, 1000), random.randint(100, 300), 150.0, 70.0],
                          "score": round(random.uniform(0.3, 0.8), 3)})
        xml.append("</annotation>")
        open(f"voc/{scene}/{name}.xml", "w").write("\n".join(xml) + "\n")
json.dump(preds, open("pred.json", "w"), indent=1)
