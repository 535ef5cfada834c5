<annotation><filename>00007.jpg</filename><size><width>200</width><height>277777777700</height><depth>3</depth></size>
<object><name>object€€€€€€€€€€ame>object</name><difficult>0</difficult><bndbox><xmin>58</xmin><ymin>67</ymin><xmax>108</xmax><ymax>‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹125</ymax></bndbox></object>
</annotation>
