// SPDX-License-Identifier: GPL-3.0-or-later
#include <sml/evaluation.h>

#include <numeric>
#include <stdexcept>

namespace sml {

Confusion_matrix::Confusion_matrix(int num_classes)
  : m_num_classes(num_classes < 0 ? 0 : num_classes),
    m_counts(std::size_t(m_num_classes) * std::size_t(m_num_classes), 0),
    m_unlabeled(std::size_t(m_num_classes), 0)
{
  if (num_classes < 0) throw std::invalid_argument("Confusion_matrix: negative number of classes");
}

std::uint64_t Confusion_matrix::gt_count(int gt) const
{
  const auto row = m_counts.begin() + std::ptrdiff_t(gt) * m_num_classes;
  return std::accumulate(row, row + m_num_classes, m_unlabeled[std::size_t(gt)]);
}

std::uint64_t Confusion_matrix::predicted_count(int predicted) const
{
  std::uint64_t n = 0;
  for (int g = 0; g < m_num_classes; ++g) n += at(g, predicted);
  return n;
}

std::uint64_t Confusion_matrix::total() const
{
  return std::accumulate(m_counts.begin(), m_counts.end(),
                         std::accumulate(m_unlabeled.begin(), m_unlabeled.end(), std::uint64_t(0)));
}

std::uint64_t Confusion_matrix::correct() const
{
  std::uint64_t n = 0;
  for (int c = 0; c < m_num_classes; ++c) n += at(c, c);
  return n;
}

Confusion_matrix& Confusion_matrix::operator+=(const Confusion_matrix& other)
{
  if (other.m_num_classes != m_num_classes)
    throw std::invalid_argument("Confusion_matrix: adding a matrix over " + std::to_string(other.m_num_classes) +
                                " classes to one over " + std::to_string(m_num_classes));
  for (std::size_t i = 0; i < m_counts.size(); ++i) m_counts[i] += other.m_counts[i];
  for (std::size_t i = 0; i < m_unlabeled.size(); ++i) m_unlabeled[i] += other.m_unlabeled[i];
  return *this;
}

} // namespace sml
