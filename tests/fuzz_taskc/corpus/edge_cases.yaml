# Edge cases the compiler accepts, compiled by the test build (tests/CMakeLists.txt) and
# checked by test_task_errors (GoodTaskFile.CompiledEdgeCasesTaskIsCorrect): long sums and
# products (balanced trees), deep nesting (temporaries), many signs, shared subexpressions,
# text that must not break the generated comments and string literals.
task: edge_cases
description: |
  A description over two lines \
  with a backslash at the end of the first and "quotes"

parameters:
  k: {value: 100, tunable: true, unit: 'N "m" \\'}
  plate_height: {value: 0.1, unit: m}

coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
  uncertainty:
    plate_error: [x, y, z, roll, pitch, yaw]

objects:
  plate:
    parent: world
    pose: [{trans: [0, 0, plate_height]}, {inv: {rpy: plate_error}}]
  tool:
    parent: world
    pose: {rpy: tool}

joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}

loops:
  contact: [world, plate, touch, tool, world]

outputs:
  - name: long_sum
    expr: "contact.x * 1 + contact.y * 2 + contact.z * 3 + contact.x * 4 + contact.y * 5 + contact.z * 6 + contact.x * 7 + contact.y * 1 + contact.z * 2 + contact.x * 3 + contact.y * 4 + contact.z * 5 + contact.x * 6 + contact.y * 7 + contact.z * 1 + contact.x * 2 + contact.y * 3 + contact.z * 4 + contact.x * 5 + contact.y * 6 + contact.z * 7 + contact.x * 1 + contact.y * 2 + contact.z * 3 + contact.x * 4 + contact.y * 5 + contact.z * 6 + contact.x * 7 + contact.y * 1 + contact.z * 2 + contact.x * 3 + contact.y * 4 + contact.z * 5 + contact.x * 6 + contact.y * 7 + contact.z * 1 + contact.x * 2 + contact.y * 3 + contact.z * 4 + contact.x * 5 + contact.y * 6 + contact.z * 7 + contact.x * 1 + contact.y * 2 + contact.z * 3 + contact.x * 4 + contact.y * 5 + contact.z * 6 + contact.x * 7 + contact.y * 1 + contact.z * 2 + contact.x * 3 + contact.y * 4 + contact.z * 5 + contact.x * 6 + contact.y * 7 + contact.z * 1 + contact.x * 2 + contact.y * 3 + contact.z * 4 + contact.x * 5 + contact.y * 6 + contact.z * 7 + contact.x * 1 + contact.y * 2 + contact.z * 3 + contact.x * 4 + contact.y * 5 + contact.z * 6 + contact.x * 7 + contact.y * 1 + contact.z * 2 + contact.x * 3 + contact.y * 4 + contact.z * 5 + contact.x * 6 + contact.y * 7 + contact.z * 1 + contact.x * 2 + contact.y * 3 + contact.z * 4 + contact.x * 5 + contact.y * 6 + contact.z * 7 + contact.x * 1 + contact.y * 2 + contact.z * 3 + contact.x * 4 + contact.y * 5 + contact.z * 6 + contact.x * 7 + contact.y * 1 + contact.z * 2 + contact.x * 3 + contact.y * 4 + contact.z * 5 + contact.x * 6 + contact.y * 7 + contact.z * 1 + contact.x * 2 - tool.x - tool.y"
  - name: sine_product
    expr: "sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)*sin(contact.y + 1 + tool.x)*sin(contact.z + 1 + tool.x)*sin(contact.x + 1 + tool.x)"
  - name: nested_sin
    expr: "sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(sin(contact.z + 1))))))))))))))))))))))))))))))))))))))))"
  - name: signs
    expr: "---------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------+++contact.x"
  - name: squares
    expr: "((((((contact.y + 1)^2)^2)^2)^2)^2)"
  - name: division_chain
    expr: "contact.x / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y) / (2 + contact.y)"
  - name: powers
    expr: "(1.1 + contact.x)^(1.2 + contact.z)^1.1"
  - name: deep_parens
    expr: "((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((contact.x * tool.z))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))"
  - name: multi_line
    expr: >-
      contact.x
      * k
    unit: 'a\nb	"c"'

nominal:
  tool.z: plate_height

range:
  tool.z: [-1, 2]
  contact.z: [-0.5, 0.5]
