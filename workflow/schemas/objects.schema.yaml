$schema: "https://json-schema.org/draft/2020-12/schema"
description: The object set file named by data.objects_file.
type: object
additionalProperties: false
required: [shape_classes, objects]
properties:
  shape_classes:                 # name -> label value, or a list of names (values spread over 0.2-0.8)
    oneOf:
      - {type: object, minProperties: 1, additionalProperties: {type: number, minimum: 0, maximum: 1}}
      - {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
  objects:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, set, shape]   # geometry and size: for a camera and the twin; mass, friction: the twin
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9_]+$"}
        set: {enum: [train, untrained]}
        shape: {type: string}
        geometry: {enum: [box, cylinder, sphere]}
        size_mm: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, maxItems: 3}
        mass_g: {type: number, exclusiveMinimum: 0}
        friction: {type: number, exclusiveMinimum: 0}
