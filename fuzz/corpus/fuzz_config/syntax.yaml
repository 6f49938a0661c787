detector:
  name: forstner
   options: [1, 2
