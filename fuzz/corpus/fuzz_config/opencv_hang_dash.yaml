 -d
y
-