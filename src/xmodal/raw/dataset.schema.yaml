# JSON schema of dataset.yaml (docs/raw-format.md): checked every time a stage reads it.
$schema: "https://json-schema.org/draft/2020-12/schema"
type: object
required: [format_version, name, rate_hz, channels, objects, shape_classes, camera, box]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
properties:
  format_version: {const: 1}
  name: {type: string, minLength: 1}
  source: {type: [string, "null"]}
  rate_hz: {$ref: "#/$defs/positive"}
  frame_rate_hz: {type: [number, "null"], exclusiveMinimum: 0}   # required with a camera: its frame rate
  channels:
    type: array
    minItems: 1
    items:
      type: object
      required: [name, unit, group]
      properties:
        name: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        unit: {type: string}
        group: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        raw_unit: {type: boolean}   # true: one of the 30 channels in the sensor's own unit (ADC counts), not converted
  shape_classes:
    type: object
    minProperties: 1
    additionalProperties: {type: number}
  objects:
    type: [array, "null"]
    items:
      type: object
      required: [id, shape_label]   # geometry and size_mm: required with a camera (the labeller reads them)
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9_]+$"}
        geometry: {enum: [box, cylinder, sphere, null]}
        size_mm: {type: [array, "null"], minItems: 1, maxItems: 3, items: {$ref: "#/$defs/positive"}}
        shape_label: {type: number}
  box:
    type: object
    required: [inner_mm]
    properties:
      inner_mm: {type: array, minItems: 3, maxItems: 3, items: {$ref: "#/$defs/positive"}}
  camera:                        # null: no camera (labels from tables, no snapshots)
    type: [object, "null"]
    required: [width_px, height_px, fovy_deg, height_mm]
    properties:
      model: {const: pinhole}
      width_px: {type: integer, minimum: 1}
      height_px: {type: integer, minimum: 1}
      fovy_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180}
      height_mm: {$ref: "#/$defs/positive"}
