 n:d
ty
-